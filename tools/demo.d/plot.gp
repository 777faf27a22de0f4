# Commanded vs measured pitch and roll over time, like Fig. 4(a-c) of the ByteWrist paper.
# gnuplot -e "datafile='circle-2s-stream.dat'; outfile='circle-2s-stream.png'; period=2;
#   mode='stream'" tools/demo.d/plot.gp
# datafile columns: t_s rpy_target_pitch rpy_meas_pitch rpy_target_roll rpy_meas_roll (tools/demo.d/report
# writes it).
set terminal pngcairo size 1200,500 font ",11"
set output outfile
set title sprintf("Motion-range circle, T = %g s, %s mode (emulated motors)", period, mode)
set xlabel "t (s)"
set ylabel "angle (rad)"
set yrange [-0.85:0.85]
set grid
set key outside right top
plot datafile using 1:2 with lines lw 2 dt 2 lc rgb "#1f77b4" title "pitch command", \
     datafile using 1:3 with lines lw 2 lc rgb "#1f77b4" title "pitch measured", \
     datafile using 1:4 with lines lw 2 dt 2 lc rgb "#d62728" title "roll command", \
     datafile using 1:5 with lines lw 2 lc rgb "#d62728" title "roll measured"

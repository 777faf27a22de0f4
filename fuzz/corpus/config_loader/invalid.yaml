motors:
  - {id: 1, model: RS03, kp: 20.0}
  - {id: 2, model: RS99}
  - {id: 3}
loop: {rate_hz: .nan}

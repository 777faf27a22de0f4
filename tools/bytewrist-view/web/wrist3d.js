// The wrist in 3-D with three.js: the base, the three legs (driving linkage, arc link) and the
// platform, drawn from the joints bytewrist-view computes with the daemon's kinematics. Nothing is
// solved here: the legs go through the points given, the platform turns by the R given. The
// posed platform's orientation, read back from three.js, is in the canvas's data-platform-rpy.
import * as THREE from '/three.module.min.js';

const Z = new THREE.Vector3(0, 0, 1);
const LINK = new THREE.MeshStandardMaterial({ color: 0x607d8b, metalness: 0.3, roughness: 0.6 });
const LEG_COLOURS = [0x1565c0, 0x2e7d32, 0xef6c00];

// A cylinder that can be stretched between two points.
class Rod {
  constructor(scene, radius, material) {
    this.mesh = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 1, 12), material);
    scene.add(this.mesh);
  }
  between(a, b) {
    const d = new THREE.Vector3().subVectors(b, a);
    this.mesh.position.copy(a).addScaledVector(d, 0.5);
    this.mesh.scale.set(1, Math.max(d.length(), 1e-6), 1);
    this.mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.normalize());
  }
}

const v3 = (p) => new THREE.Vector3(p[0], p[1], p[2]);

export class Wrist3D {
  constructor(canvas, geometry) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true,
                                              preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setSize(canvas.width, canvas.height, false);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf6f7f9);
    const camera = new THREE.PerspectiveCamera(35, canvas.width / canvas.height, 1, 2000);
    camera.up.copy(Z);
    camera.position.set(120, -135, 105);
    camera.lookAt(0, 0, geometry.h * 0.7);
    this.camera = camera;
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.7));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(60, -80, 150);
    this.scene.add(sun);

    // The base: a disk under the joint circle and the common motor axis.
    const base = new THREE.Mesh(new THREE.CylinderGeometry(geometry.R1 + 8, geometry.R1 + 8, 4, 48),
                                new THREE.MeshStandardMaterial({ color: 0xb0bec5 }));
    base.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), Z);
    base.position.set(0, 0, -6);
    this.scene.add(base);
    const axis = new Rod(this.scene, 1.2, LINK);
    axis.between(new THREE.Vector3(0, 0, -8), new THREE.Vector3(0, 0, 0));

    this.legs = LEG_COLOURS.map((colour) => {
      const material = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.5 });
      const rods = [];
      const joints = [];
      for (let k = 0; k < 16; k++) rods.push(new Rod(this.scene, 1.6, material));
      for (let k = 0; k < 2; k++) {
        const j = new THREE.Mesh(new THREE.SphereGeometry(2.6, 16, 12), LINK);
        this.scene.add(j);
        joints.push(j);
      }
      return { rods, joints };
    });

    // The platform, made at home about O1 and turned by R.
    this.platform = new THREE.Group();
    this.scene.add(this.platform);
    this.platformBuilt = false;
    this.rpy = null;
  }

  buildPlatform(home) {
    const shape = new THREE.BufferGeometry();
    shape.setAttribute('position', new THREE.Float32BufferAttribute(home.flat(), 3));
    shape.setIndex([0, 1, 2]);
    shape.computeVertexNormals();
    const plate = new THREE.Mesh(shape, new THREE.MeshStandardMaterial({
      color: 0x37474f, side: THREE.DoubleSide, transparent: true, opacity: 0.85 }));
    this.platform.add(plate);
    const tool = new THREE.Mesh(new THREE.CylinderGeometry(2.2, 2.2, 22, 16),
                                new THREE.MeshStandardMaterial({ color: 0xc62828 }));
    tool.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), Z);
    tool.position.set(0, 0, 11);
    this.platform.add(tool);
    this.platformBuilt = true;
  }

  update(pose) {
    // Drawn again only when the wrist moved (a still wrist costs the browser nothing).
    const key = JSON.stringify([pose.R, pose.legs.map((leg) => leg.base)]);
    if (key === this.drawn) return;
    this.drawn = key;
    if (!this.platformBuilt) this.buildPlatform(pose.platform_home);
    pose.legs.forEach((leg, i) => {
      // The driving linkage from the motor axis to P_i, the l2 segment to the arc, the arc, the
      // l1 segment to the platform joint.
      const path = [new THREE.Vector3(0, 0, 0), v3(leg.base), ...leg.arc.map(v3), v3(leg.platform)];
      const { rods, joints } = this.legs[i];
      rods.forEach((rod, k) => {
        const visible = k + 1 < path.length;
        rod.mesh.visible = visible;
        if (visible) rod.between(path[k], path[k + 1]);
      });
      joints[0].position.copy(v3(leg.base));
      joints[1].position.copy(v3(leg.platform));
    });
    const R = pose.R;
    const m = new THREE.Matrix4().set(R[0][0], R[0][1], R[0][2], 0, R[1][0], R[1][1], R[1][2], 0,
                                      R[2][0], R[2][1], R[2][2], 0, 0, 0, 0, 1);
    this.platform.position.copy(v3(pose.centre));
    this.platform.quaternion.setFromRotationMatrix(m);
    this.platform.updateMatrixWorld(true);
    // Read back what three.js drew: R = Rz(yaw) Ry(pitch) Rx(roll) is three.js's order 'ZYX'.
    const e = new THREE.Euler().setFromRotationMatrix(this.platform.matrixWorld, 'ZYX');
    this.rpy = [e.x, e.y, e.z];
    this.canvas.dataset.platformRpy = JSON.stringify(this.rpy);
    this.renderer.render(this.scene, this.camera);
  }
}

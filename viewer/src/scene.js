// The 3D view: the result's geoms (result.scene) on their bodies, posed per frame from
// result.frames, the executed (MuJoCo) object as a translucent ghost, and per-frame CQDC contact
// points with impulse arrows. World frame Z-up, as in MuJoCo.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

// MuJoCo draws geom groups 0–2 by default; 3+ hold collision-only stand-ins.
const VISIBLE_GROUPS = 3;
const BACKGROUND = 0xf4f5f7;
const PLANE_EXTENT = 2.0;  // Half-extent [m] drawn for an infinite plane (size 0).

// A three.js geometry for a MuJoCo geom (sizes: half-extents / radius, half-length).
function geomGeometry(geom, meshes) {
  const [a, b, c] = geom.size;
  switch (geom.type) {
    case 'sphere':
      return new THREE.SphereGeometry(a, 32, 16);
    case 'ellipsoid':
      return new THREE.SphereGeometry(1, 32, 16).scale(a, b, c);
    case 'capsule':
      return new THREE.CapsuleGeometry(a, 2 * b, 8, 24).rotateX(Math.PI / 2);
    case 'cylinder':
      return new THREE.CylinderGeometry(a, a, 2 * b, 32).rotateX(Math.PI / 2);
    case 'box':
      return new THREE.BoxGeometry(2 * a, 2 * b, 2 * c);
    case 'plane':
      return new THREE.PlaneGeometry(2 * (a || PLANE_EXTENT), 2 * (b || PLANE_EXTENT));
    case 'mesh': {
      const mesh = meshes[geom.mesh];
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(mesh.vertices, 3));
      geometry.setIndex(mesh.faces);
      geometry.computeVertexNormals();
      return geometry;
    }
    default:
      return null;  // hfield: not drawn.
  }
}

function setPose(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.quaternion.set(pose[4], pose[5], pose[6], pose[3]);  // three.js: x, y, z, w.
}

// Body groups holding the visible geoms; `ghost` draws them translucent and unlit.
function buildBodies(result, bodyNames, ghost) {
  const bodies = new Map(bodyNames.map((name) => [name, new THREE.Group()]));
  for (const geom of result.scene.geoms) {
    if (geom.group >= VISIBLE_GROUPS || !bodies.has(geom.body)) continue;
    const geometry = geomGeometry(geom, result.scene.meshes);
    if (geometry === null) continue;
    const [r, g, b, alpha] = geom.rgba;
    const material = ghost
      // Drawn in front of a coplanar solid (polygon offset) where the two poses agree.
      ? new THREE.MeshBasicMaterial({ color: 0x2a7fff, transparent: true, opacity: 0.35,
                                      depthWrite: false, polygonOffset: true,
                                      polygonOffsetFactor: -1, polygonOffsetUnits: -4 })
      : new THREE.MeshStandardMaterial({ color: new THREE.Color(r, g, b), roughness: 0.7,
                                         transparent: alpha < 1, opacity: alpha,
                                         side: geom.type === 'plane' ? THREE.DoubleSide
                                                                     : THREE.FrontSide });
    const mesh = new THREE.Mesh(geometry, material);
    setPose(mesh, [...geom.pos, ...geom.quat]);
    mesh.userData.isPlane = geom.type === 'plane';
    bodies.get(geom.body).add(mesh);
  }
  return bodies;
}

export class SceneView {
  constructor(container, result) {
    this.result = result;
    this.frames = result.frames;
    this.objectBody = result.object.body;
    this.objectRow = this.frames.bodies.indexOf(this.objectBody);

    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.renderer.setClearColor(BACKGROUND);
    container.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, -1.5, 3);
    this.scene.add(sun);

    this.bodies = buildBodies(result, this.frames.bodies, false);
    for (const body of this.bodies.values()) this.scene.add(body);
    this.ghost = buildBodies(result, [this.objectBody], true).get(this.objectBody);
    this.scene.add(this.ghost);

    this.contactGroup = new THREE.Group();
    this.impulseGroup = new THREE.Group();
    this.scene.add(this.contactGroup, this.impulseGroup);
    this.setBodyPoses(0);
    this.size = Math.max(this.movingBounds().getSize(new THREE.Vector3()).length(), 0.05);
    this.impulseScale = this.chooseImpulseScale();

    this.camera = new THREE.PerspectiveCamera(40, 1, 0.005, 100);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());

    this.frame = 0;
    this.setFrame(0);
    this.frameCamera();
    new ResizeObserver(() => this.resize(container)).observe(container);
    this.resize(container);
  }

  get frameCount() {
    return this.frames.predicted.length;
  }

  // Arrow length per unit impulse: the largest impulse of the plan is drawn a quarter of the
  // size of the robot and objects at the first frame.
  chooseImpulseScale() {
    let largest = 0;
    for (const frame of this.result.contacts) {
      for (const c of frame.contacts) largest = Math.max(largest, Math.hypot(...c.impulse));
    }
    return largest > 0 ? 0.25 * this.size / largest : 0;
  }

  // Bounding box of the non-plane geoms at the current poses.
  movingBounds() {
    const box = new THREE.Box3();
    this.scene.updateMatrixWorld(true);
    for (const body of this.bodies.values()) {
      body.traverse((o) => {
        if (o.isMesh && !o.userData.isPlane) box.expandByObject(o);
      });
    }
    return box;
  }

  frameCamera() {
    const center = this.movingBounds().getCenter(new THREE.Vector3());
    // Screen up is against gravity; a task whose gravity lies in the x-y plane (the planar hand)
    // is seen from +z, any other from above and in front.
    const up = new THREE.Vector3(...this.result.scene.gravity).negate();
    const inPlane = up.lengthSq() > 0 && Math.abs(up.z) < 0.5 * up.length();
    this.camera.up.copy(inPlane ? up.normalize() : new THREE.Vector3(0, 0, 1));
    const view = inPlane ? new THREE.Vector3(0.2, 0.2, 1) : new THREE.Vector3(0.6, -1.2, 0.9);
    this.camera.position.copy(center).addScaledVector(view.normalize(),
                                                      (inPlane ? 1.6 : 2.6) * this.size);
    this.controls.target.copy(center);
    this.controls.update();
  }

  resize(container) {
    const width = Math.max(container.clientWidth, 1);
    const height = Math.max(container.clientHeight, 1);
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  setBodyPoses(index) {
    const poses = this.frames.predicted[index].poses;
    this.frames.bodies.forEach((name, row) => setPose(this.bodies.get(name), poses[row]));
    const executed = this.frames.executed;
    if (executed.length > 0 && this.objectRow >= 0) {
      setPose(this.ghost, executed[Math.min(index, executed.length - 1)].poses[this.objectRow]);
    }
  }

  setFrame(index) {
    this.frame = Math.max(0, Math.min(this.frameCount - 1, Math.round(index)));
    this.setBodyPoses(this.frame);
    this.drawContacts(this.result.contacts[this.frame]);
    this.render();
  }

  drawContacts(frame) {
    for (const group of [this.contactGroup, this.impulseGroup]) {
      for (const child of group.children) child.geometry?.dispose();
      group.clear();
    }
    if (!frame) return;
    const dotRadius = 0.015 * this.size;
    // Contacts lie between (or inside) the touching geoms: drawn on top, without depth test.
    const overlay = (object) => {
      object.renderOrder = 1;
      object.traverse((o) => { if (o.material) o.material.depthTest = false; });
      return object;
    };
    for (const c of frame.contacts) {
      const dot = new THREE.Mesh(new THREE.SphereGeometry(dotRadius, 12, 8),
                                 new THREE.MeshBasicMaterial({ color: 0xd62728 }));
      dot.position.set(...c.point);
      this.contactGroup.add(overlay(dot));
      const impulse = new THREE.Vector3(...c.impulse);
      const length = impulse.length() * this.impulseScale;
      if (length > 1e-6) {
        this.impulseGroup.add(overlay(new THREE.ArrowHelper(impulse.normalize(),
                                                            new THREE.Vector3(...c.point), length,
                                                            0x2ca02c, 0.25 * length,
                                                            0.12 * length)));
      }
    }
  }

  setVisible(layer, visible) {
    const object = { contacts: this.contactGroup, impulses: this.impulseGroup,
                     ghost: this.ghost }[layer];
    object.visible = visible;
    this.render();
  }

  // World position of the object body as drawn now.
  objectWorldPosition() {
    const body = this.bodies.get(this.objectBody);
    body.updateMatrixWorld(true);
    return body.getWorldPosition(new THREE.Vector3()).toArray();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}

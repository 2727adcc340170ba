// The 3D view of the dashboard (three.js): the person and the exoskeleton from their URDFs, posed
// by sim/poses (live) or a run's poses.csv (replay); on the floor the support polygon, the CoP,
// the DCM, the balance-loss ellipse, the planned and the landed steps; the push as an arrow at its
// point of application; an orbit camera that follows the pelvis. World frame: x forward, y left, z up.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

export type Vec3 = [number, number, number];
export type Quat = [number, number, number, number];  // x, y, z, w
export interface Pose { p: Vec3; q: Quat }

/// A body's links as its URDF has them: each link's parent and collision boxes.
export interface BodyModel {
  parent: Map<string, string>;
  boxes: Map<string, { centre: Vec3; size: Vec3 }[]>;
  com: Map<string, Vec3>;
  legLength: number;  // hip joint to sole, m (the subject's height from it)
}

/// What one moment shows; positions in the world frame (x forward, y left, z up).
export interface Moment {
  human: Pose[]; exo: Pose[];           // in the order of the link names given to the view
  contact: [boolean, boolean];          // left, right foot on the ground
  cop?: [number, number]; dcm?: [number, number];
  ellipse?: [number, number][];         // the balance-loss ellipse, a closed outline
  plan?: [number, number];              // the controller's planned step
  landed: [number, number][];           // the person's landed steps
  push?: { at: Vec3; force: Vec3 };     // N
}

export function parseUrdf(text: string): BodyModel {
  const doc = new DOMParser().parseFromString(text, "application/xml");
  if (doc.getElementsByTagName("parsererror").length > 0) throw new Error("not a well-formed URDF");
  const nums = (s: string | null, n: number): number[] => {
    const v = (s ?? "").trim().split(/\s+/).map(Number);
    return v.length === n && v.every(Number.isFinite) ? v : new Array(n).fill(0);
  };
  const parent = new Map<string, string>();
  const joints = new Map<string, Vec3>();
  for (const j of Array.from(doc.getElementsByTagName("joint"))) {
    const c = j.getElementsByTagName("child")[0]?.getAttribute("link");
    const p = j.getElementsByTagName("parent")[0]?.getAttribute("link");
    if (c && p) {
      parent.set(c, p);
      joints.set(c, nums(j.getElementsByTagName("origin")[0]?.getAttribute("xyz") ?? "0 0 0", 3) as Vec3);
    }
  }
  const boxes = new Map<string, { centre: Vec3; size: Vec3 }[]>();
  const com = new Map<string, Vec3>();
  for (const l of Array.from(doc.getElementsByTagName("link"))) {
    const name = l.getAttribute("name") ?? "";
    const inertial = l.getElementsByTagName("inertial")[0];
    com.set(name, nums(inertial?.getElementsByTagName("origin")[0]?.getAttribute("xyz") ?? "0 0 0", 3) as Vec3);
    for (const c of Array.from(l.getElementsByTagName("collision"))) {
      const box = c.getElementsByTagName("box")[0];
      if (!box) continue;
      const centre = nums(c.getElementsByTagName("origin")[0]?.getAttribute("xyz") ?? "0 0 0", 3) as Vec3;
      (boxes.get(name) ?? boxes.set(name, []).get(name)!).push({ centre, size: nums(box.getAttribute("size"), 3) as Vec3 });
    }
  }
  // the left leg's chain down to the foot, and the foot box's bottom: the standing hip height
  let legLength = 0;
  const foot = [...boxes.keys()].find((n) => n.includes("left") && n.includes("foot"));
  for (let l = foot; l && parent.has(l); l = parent.get(l)) legLength += Math.abs(joints.get(l)![2]);
  if (foot) { const b = boxes.get(foot)![0]; legLength += -(b.centre[2] - b.size[2] / 2); }
  return { parent, boxes, com, legLength: legLength || 0.9 };
}

const HUMAN = 0x1f3b73, EXO = 0xe07b00;

/// A push's height above the hips when the run does not say (exo_push's and the page's default).
export const PUSH_HEIGHT_M = 0.3;

/// The point a push acts on: on the pelvis' z axis (R e_z), height_m above the hips.
export function pushPoint(pelvis: Pose, height_m: number): Vec3 {
  const [x, y, z, w] = pelvis.q, p = pelvis.p;
  const zx = 2 * (x * z + w * y), zy = 2 * (y * z - w * x), zz = 1 - 2 * (x * x + y * y);
  return [p[0] + height_m * zx, p[1] + height_m * zy, p[2] + height_m * zz];
}

export class Scene3D {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera: THREE.PerspectiveCamera;
  private readonly controls: OrbitControls;
  private readonly humanSegs: THREE.Mesh[] = [];
  private readonly exoSegs: THREE.Mesh[] = [];
  private readonly feet: THREE.Mesh[] = [];
  private readonly head: THREE.Mesh;
  private readonly floorMarks = new THREE.Group();
  private readonly arrow: THREE.ArrowHelper;
  private readonly humanIndex = new Map<string, number>();
  private readonly exoIndex = new Map<string, number>();
  private readonly height: number;
  private followed: THREE.Vector3 | null = null;
  private pending = false;

  constructor(readonly canvas: HTMLCanvasElement, readonly human: BodyModel, readonly exo: BodyModel | null,
              humanLinks: string[], exoLinks: string[]) {
    // preserveDrawingBuffer: the picture can be read back (the browser test does)
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.renderer.setClearColor(0xf4f6f8);
    humanLinks.forEach((n, i) => this.humanIndex.set(n, i));
    exoLinks.forEach((n, i) => this.exoIndex.set(n, i));
    this.height = human.legLength / 0.53;  // Winter: the hip joint at 0.530 of the height
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(2.2, -2.6, 1.6);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0, 0.8);
    this.controls.addEventListener("change", () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(10, 50, 0xc8ced6, 0xdde2e8);
    grid.rotation.x = Math.PI / 2;  // in the x-y plane
    this.scene.add(grid);
    this.scene.add(this.floorMarks);
    const cylinder = new THREE.CylinderGeometry(1, 1, 1, 12);  // along y, scaled per segment
    const humanMat = new THREE.MeshStandardMaterial({ color: HUMAN, roughness: 0.7 });
    const exoMat = new THREE.MeshStandardMaterial({ color: EXO, roughness: 0.5, metalness: 0.2 });
    for (let i = 0; i < humanLinks.length + 1; ++i) {
      const m = new THREE.Mesh(cylinder, humanMat); m.scale.set(0.03, 1, 0.03); this.humanSegs.push(m); this.scene.add(m);
    }
    for (let i = 0; i < exoLinks.length + 1; ++i) {
      const m = new THREE.Mesh(cylinder, exoMat); m.scale.set(0.018, 1, 0.018); this.exoSegs.push(m); this.scene.add(m);
    }
    for (const [name, shapes] of human.boxes) {
      if (!name.includes("foot")) continue;
      for (const b of shapes) {
        const m = new THREE.Mesh(new THREE.BoxGeometry(...b.size), humanMat);
        m.userData = { link: name, centre: b.centre };
        this.feet.push(m); this.scene.add(m);
      }
    }
    this.head = new THREE.Mesh(new THREE.SphereGeometry(0.065 * this.height, 20, 14), humanMat);
    this.scene.add(this.head);
    this.arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.3, 0xc62828, 0.08, 0.05);
    this.scene.add(this.arrow);
    this.resize();
    new ResizeObserver(() => { this.resize(); this.render(); }).observe(canvas);
  }

  private resize(): void {
    const w = this.canvas.clientWidth || 520, h = this.canvas.clientHeight || 420;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  private static place(seg: THREE.Mesh, a: THREE.Vector3, b: THREE.Vector3): void {
    const d = new THREE.Vector3().subVectors(b, a);
    const len = d.length();
    seg.visible = len > 1e-3;
    if (!seg.visible) return;
    seg.position.copy(a).addScaledVector(d, 0.5);
    seg.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.divideScalar(len));
    seg.scale.y = len;
  }

  /// The segments of a body from joint to joint; beside: each shifted sideways (along the parent
  /// link's y) by its parent's centre of mass, as the exoskeleton's bars run beside the legs.
  private body(model: BodyModel, index: Map<string, number>, poses: Pose[], segs: THREE.Mesh[], beside: boolean): void {
    let k = 0;
    for (const [child, parent] of model.parent) {
      const c = index.get(child), p = index.get(parent);
      if (c === undefined || p === undefined || !poses[c] || !poses[p] || k >= segs.length) continue;
      const side = beside ? (model.com.get(parent) ?? [0, 0, 0])[1] : 0;
      const shift = new THREE.Vector3(0, side, 0).applyQuaternion(
        new THREE.Quaternion(poses[p].q[0], poses[p].q[1], poses[p].q[2], poses[p].q[3]));
      Scene3D.place(segs[k++], new THREE.Vector3(...poses[p].p).add(shift), new THREE.Vector3(...poses[c].p).add(shift));
    }
    for (; k < segs.length; ++k) segs[k].visible = false;
  }

  private static world(pose: Pose, local: Vec3): THREE.Vector3 {
    const q = new THREE.Quaternion(pose.q[0], pose.q[1], pose.q[2], pose.q[3]);
    return new THREE.Vector3(...local).applyQuaternion(q).add(new THREE.Vector3(...pose.p));
  }

  /// Shows a moment (and renders it).
  show(m: Moment): void {
    if (m.human.length === 0) return;
    this.body(this.human, this.humanIndex, m.human, this.humanSegs, false);
    // the trunk, from the pelvis along its axis to the shoulders, and the head
    const pelvis = m.human[0];
    const last = this.humanSegs[this.humanSegs.length - 1];
    Scene3D.place(last, new THREE.Vector3(...pelvis.p), Scene3D.world(pelvis, [0, 0, 0.288 * this.height]));
    this.head.position.copy(Scene3D.world(pelvis, [0, 0, (0.288 + 0.05 + 0.065) * this.height]));
    for (const f of this.feet) {
      const i = this.humanIndex.get(f.userData.link as string);
      if (i === undefined || !m.human[i]) continue;
      f.position.copy(Scene3D.world(m.human[i], f.userData.centre as Vec3));
      f.quaternion.set(m.human[i].q[0], m.human[i].q[1], m.human[i].q[2], m.human[i].q[3]);
    }
    if (this.exo && m.exo.length > 0) {
      this.body(this.exo, this.exoIndex, m.exo, this.exoSegs, true);
      // the back module: from its frame through its centre of mass
      const back = m.exo[0], c = this.exo.com.get([...this.exoIndex.keys()][0]) ?? [0, 0, 0];
      Scene3D.place(this.exoSegs[this.exoSegs.length - 1], new THREE.Vector3(...back.p),
                    Scene3D.world(back, [2 * c[0], 2 * c[1], 2 * c[2]]));
    } else {
      for (const s of this.exoSegs) s.visible = false;
    }
    this.floor(m);
    if (m.push && Math.hypot(...m.push.force) > 1) {
      const f = new THREE.Vector3(...m.push.force);
      const len = f.length() / 1000;  // 0.1 m per 100 N
      const dir = f.clone().normalize();
      this.arrow.position.copy(new THREE.Vector3(...m.push.at).addScaledVector(dir, -len));
      this.arrow.setDirection(dir);
      this.arrow.setLength(len, Math.min(0.1, 0.4 * len), 0.05);
      this.arrow.visible = true;
    } else {
      this.arrow.visible = false;
    }
    // the camera follows the pelvis over the floor
    const now = new THREE.Vector3(pelvis.p[0], pelvis.p[1], 0);
    if (this.followed) {
      const d = now.clone().sub(this.followed);
      this.camera.position.add(d);
      this.controls.target.add(d);
    } else {
      this.controls.target.set(pelvis.p[0], pelvis.p[1], 0.8);
      this.camera.position.set(pelvis.p[0] + 1.7, pelvis.p[1] - 2.0, 1.4);
    }
    this.followed = now;
    this.controls.update();
    this.render();
  }

  private floor(m: Moment): void {
    for (const c of [...this.floorMarks.children]) {
      this.floorMarks.remove(c);
      const o = c as THREE.Mesh;
      o.geometry?.dispose();
    }
    const z = 0.002;
    const line = (pts: [number, number][], colour: number, closed: boolean, dashed = false) => {
      const g = new THREE.BufferGeometry().setFromPoints(pts.map(([x, y]) => new THREE.Vector3(x, y, z)));
      const mat = dashed ? new THREE.LineDashedMaterial({ color: colour, dashSize: 0.02, gapSize: 0.015 })
                         : new THREE.LineBasicMaterial({ color: colour });
      const l = closed ? new THREE.LineLoop(g, mat) : new THREE.Line(g, mat);
      if (dashed) l.computeLineDistances();
      this.floorMarks.add(l);
    };
    const disc = (x: number, y: number, r: number, colour: number, ring = false) => {
      const g = ring ? new THREE.RingGeometry(r * 0.7, r, 24) : new THREE.CircleGeometry(r, 24);
      const d = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: colour, side: THREE.DoubleSide }));
      d.position.set(x, y, z * 2);
      this.floorMarks.add(d);
    };
    // the support polygon: the convex hull of the soles on the ground
    const corners: [number, number][] = [];
    for (const f of this.feet) {
      const side = (f.userData.link as string).includes("left") ? 0 : 1;
      if (!m.contact[side]) continue;
      const b = (f.geometry as THREE.BoxGeometry).parameters;
      for (const sx of [-0.5, 0.5]) for (const sy of [-0.5, 0.5]) {
        const v = new THREE.Vector3(sx * b.width, sy * b.height, 0).applyQuaternion(f.quaternion).add(f.position);
        corners.push([v.x, v.y]);
      }
    }
    if (corners.length >= 3) line(hull(corners), 0x2b8a3e, true);
    if (m.ellipse) line(m.ellipse, 0xc92a2a, true, true);
    if (m.cop) disc(m.cop[0], m.cop[1], 0.015, 0xf08c00);
    if (m.dcm) disc(m.dcm[0], m.dcm[1], 0.022, 0xae3ec9);
    if (m.plan) {
      const [x, y] = m.plan, s = 0.04;
      line([[x - s, y - s], [x + s, y + s]], 0x2b8a3e, false);
      line([[x - s, y + s], [x + s, y - s]], 0x2b8a3e, false);
    }
    for (const [x, y] of m.landed) disc(x, y, 0.035, 0x495057, true);
  }

  /// Renders at the next animation frame (once, however often asked).
  render(): void {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.renderer.render(this.scene, this.camera); });
  }

  /// Renders now (for the test's read-back).
  renderNow(): void { this.renderer.render(this.scene, this.camera); }
}

/// The convex hull of points, counter-clockwise (Andrew's monotone chain).
function hull(points: [number, number][]): [number, number][] {
  const p = [...points].sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const cross = (o: [number, number], a: [number, number], b: [number, number]) =>
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower: [number, number][] = [], upper: [number, number][] = [];
  for (const q of p) { while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], q) <= 0) lower.pop(); lower.push(q); }
  for (const q of p.reverse()) { while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], q) <= 0) upper.pop(); upper.push(q); }
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}

/// The balance-loss ellipse (x - c)^T cov^-1 (x - c) = threshold as an outline.
export function ellipse(cx: number, cy: number, a: number, b: number, d: number, thr: number): [number, number][] | undefined {
  if (!(a > 0 && d > 0 && thr > 0)) return undefined;
  const tr = a + d, det = a * d - b * b, disc = Math.sqrt(Math.max(0, tr * tr / 4 - det));
  const l1 = tr / 2 + disc, l2 = Math.max(0, tr / 2 - disc);
  const ang = Math.atan2(l1 - a, b || 1e-12);
  const out: [number, number][] = [];
  for (let k = 0; k < 48; ++k) {
    const s = (2 * Math.PI * k) / 48;
    const u = Math.sqrt(thr * l1) * Math.cos(s), v = Math.sqrt(thr * l2) * Math.sin(s);
    out.push([cx + u * Math.cos(ang) - v * Math.sin(ang), cy + u * Math.sin(ang) + v * Math.cos(ang)]);
  }
  return out;
}

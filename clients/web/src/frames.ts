// The API speaks the image-target frame in Unity axes (x right, y up, z forward, left-handed);
// three.js is right-handed with z toward the viewer. Everything drawn goes through here.

export interface Vec3 {
  x: number;
  y: number;
  z: number;
}
export interface Quat {
  x: number;
  y: number;
  z: number;
  w: number;
}

export const unityToThree = (p: Vec3): Vec3 => ({ x: p.x, y: p.y, z: -p.z });
export const threeToUnity = unityToThree; // the mirror is its own inverse

// Mirroring z flips the handedness: a rotation keeps its z axis component and negates the others.
export const unityQuatToThree = (q: Quat): Quat => ({ x: -q.x, y: -q.y, z: q.z, w: q.w });

/** A Unity rotation's yaw about +y in degrees: 0 faces +z, +90 faces +x. */
export function yawDeg(q: Quat): number {
  return (Math.atan2(2 * (q.w * q.y + q.x * q.z), 1 - 2 * (q.x * q.x + q.y * q.y)) * 180) / Math.PI;
}

/** The Unity rotation about +y that faces from ``from`` toward ``to`` across the floor. */
export function facing(from: Vec3, to: Vec3): Quat {
  const yaw = Math.atan2(to.x - from.x, to.z - from.z);
  return { x: 0, y: Math.sin(yaw / 2), z: 0, w: Math.cos(yaw / 2) };
}

/**
 * The image target laid on the real floor, found by pointing at its centre and then at its
 * forward arrow (both in the XR space's three.js coordinates, floor height y).
 */
export interface TargetPlacement {
  origin: Vec3;
  yaw: number;
} // yaw: three.js rotation about +y

export function placeTarget(centre: Vec3, ahead: Vec3): TargetPlacement {
  const dx = ahead.x - centre.x,
    dz = ahead.z - centre.z;
  if (Math.hypot(dx, dz) < 0.05) throw new Error("point at the arrow, at least 5 cm from the centre");
  // The target's forward (Unity +z) is three.js -z in its own frame; rotate that onto the arrow.
  return { origin: { x: centre.x, y: centre.y, z: centre.z }, yaw: Math.atan2(-dx, -dz) };
}

/** A point of the XR space (three.js) in the target frame (Unity axes). */
export function worldToTarget(t: TargetPlacement, p: Vec3): Vec3 {
  const dx = p.x - t.origin.x,
    dy = p.y - t.origin.y,
    dz = p.z - t.origin.z;
  const c = Math.cos(-t.yaw),
    s = Math.sin(-t.yaw);
  // rotate by -yaw about +y (three.js), then mirror into Unity axes
  const lx = c * dx + s * dz,
    lz = -s * dx + c * dz;
  return threeToUnity({ x: lx, y: dy, z: lz });
}

/** A target-frame point (Unity axes) in the XR space (three.js). */
export function targetToWorld(t: TargetPlacement, u: Vec3): Vec3 {
  const l = unityToThree(u);
  const c = Math.cos(t.yaw),
    s = Math.sin(t.yaw);
  return { x: t.origin.x + c * l.x + s * l.z, y: t.origin.y + l.y, z: t.origin.z - s * l.x + c * l.z };
}

// --- ROS (REP 103: x forward, y left, z up) ------------------------------------------------------

/** A target-frame pose (Unity axes) in the target frame's ROS axes: (x, y, z) → (z, −x, y), q → (z, −x, y, −w). */
export function unityToRos(p: Vec3, q: Quat): { position: Vec3; orientation: Quat } {
  return { position: { x: p.z, y: -p.x, z: p.y }, orientation: { x: q.z, y: -q.x, z: q.y, w: -q.w } };
}

/** map ← target as the daemon configures it: a translation and a rotation, both in ROS axes. */
export interface RosTransform {
  translation: Vec3;
  rotation: Quat;
}
export const IDENTITY: RosTransform = { translation: { x: 0, y: 0, z: 0 }, rotation: { x: 0, y: 0, z: 0, w: 1 } };

const qmul = (a: Quat, b: Quat): Quat => ({
  w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
  x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
  y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
  z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
});

const conj = (q: Quat): Quat => ({ x: -q.x, y: -q.y, z: -q.z, w: q.w });

function rotate(q: Quat, v: Vec3): Vec3 {
  const r = qmul(qmul(q, { x: v.x, y: v.y, z: v.z, w: 0 }), conj(q));
  return { x: r.x, y: r.y, z: r.z };
}

/** A target-frame pose (Unity axes) in the robot's map frame (ROS axes), with w ≥ 0. */
export function targetToMap(
  p: Vec3,
  q: Quat,
  mapFromTarget: RosTransform = IDENTITY,
): { position: Vec3; orientation: Quat } {
  const ros = unityToRos(p, q);
  const t = rotate(mapFromTarget.rotation, ros.position);
  let o = qmul(mapFromTarget.rotation, ros.orientation);
  if (o.w < 0) o = { x: -o.x, y: -o.y, z: -o.z, w: -o.w }; // the same rotation, the usual sign
  const tr = mapFromTarget.translation;
  return { position: { x: t.x + tr.x, y: t.y + tr.y, z: t.z + tr.z }, orientation: o };
}

/** A map-frame point (ROS axes) in the target frame (Unity axes): target ← map is map ← target inverted. */
export function mapToTarget(p: Vec3, mapFromTarget: RosTransform = IDENTITY): Vec3 {
  const t = mapFromTarget.translation;
  const ros = rotate(conj(mapFromTarget.rotation), { x: p.x - t.x, y: p.y - t.y, z: p.z - t.z });
  return { x: -ros.y, y: ros.z, z: ros.x }; // ROS (x, y, z) = Unity (z, −x, y)
}

/** ROS yaw (about +z, counter-clockwise from +x) of a ROS quaternion, degrees. */
export const rosYawDeg = (q: Quat) =>
  (Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)) * 180) / Math.PI;

/** A pose as a geometry_msgs/PoseStamped in YAML, as `ros2 topic pub` takes it. */
export function poseStampedYaml(frameId: string, pose: { position: Vec3; orientation: Quat }): string {
  const n = (v: number) => String(Math.round(v * 1e6) / 1e6 + 0); // +0: no "-0"
  const { position: p, orientation: o } = pose;
  return [
    "header:",
    `  frame_id: ${frameId}`,
    "pose:",
    `  position: {x: ${n(p.x)}, y: ${n(p.y)}, z: ${n(p.z)}}`,
    `  orientation: {x: ${n(o.x)}, y: ${n(o.y)}, z: ${n(o.z)}, w: ${n(o.w)}}`,
  ].join("\n");
}

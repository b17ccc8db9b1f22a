// The API speaks the image-target frame in Unity axes (x right, y up, z forward, left-handed);
// three.js is right-handed with z toward the viewer. Everything drawn goes through here.

export interface Vec3 { x: number; y: number; z: number }
export interface Quat { x: number; y: number; z: number; w: number }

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
export interface TargetPlacement { origin: Vec3; yaw: number } // yaw: three.js rotation about +y

export function placeTarget(centre: Vec3, ahead: Vec3): TargetPlacement {
  const dx = ahead.x - centre.x, dz = ahead.z - centre.z;
  if (Math.hypot(dx, dz) < 0.05) throw new Error("point at the arrow, at least 5 cm from the centre");
  // The target's forward (Unity +z) is three.js -z in its own frame; rotate that onto the arrow.
  return { origin: { x: centre.x, y: centre.y, z: centre.z }, yaw: Math.atan2(-dx, -dz) };
}

/** A point of the XR space (three.js) in the target frame (Unity axes). */
export function worldToTarget(t: TargetPlacement, p: Vec3): Vec3 {
  const dx = p.x - t.origin.x, dy = p.y - t.origin.y, dz = p.z - t.origin.z;
  const c = Math.cos(-t.yaw), s = Math.sin(-t.yaw);
  // rotate by -yaw about +y (three.js), then mirror into Unity axes
  const lx = c * dx + s * dz, lz = -s * dx + c * dz;
  return threeToUnity({ x: lx, y: dy, z: lz });
}

/** A target-frame point (Unity axes) in the XR space (three.js). */
export function targetToWorld(t: TargetPlacement, u: Vec3): Vec3 {
  const l = unityToThree(u);
  const c = Math.cos(t.yaw), s = Math.sin(t.yaw);
  return { x: t.origin.x + c * l.x + s * l.z, y: t.origin.y + l.y, z: t.origin.z - s * l.x + c * l.z };
}

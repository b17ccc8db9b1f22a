import { describe, expect, it } from "vitest";
import {
  facing,
  placeTarget,
  poseStampedYaml,
  rosYawDeg,
  targetToMap,
  targetToWorld,
  unityQuatToThree,
  unityToThree,
  worldToTarget,
  yawDeg,
} from "../src/frames";

const close = (a: number, b: number, eps = 1e-9) => expect(Math.abs(a - b)).toBeLessThan(eps);

describe("frames", () => {
  it("mirrors Unity's left-handed axes into three.js", () => {
    expect(unityToThree({ x: 1, y: 2, z: 3 })).toEqual({ x: 1, y: 2, z: -3 });
  });

  it("yaw: 0 faces +z, +90 faces +x, as atan2(dx, dz)", () => {
    close(yawDeg(facing({ x: 0, y: 0, z: 0 }, { x: 0, y: 0, z: 5 })), 0);
    close(yawDeg(facing({ x: 0, y: 0, z: 0 }, { x: 2, y: 0, z: 0 })), 90);
    close(yawDeg(facing({ x: 1, y: 0, z: 1 }, { x: 0, y: 0, z: 0 })), -135);
  });

  it("a Unity rotation and its three.js twin turn Unity forward into the same direction", () => {
    const q = facing({ x: 0, y: 0, z: 0 }, { x: 3, y: 0, z: 4 }); // yaw atan2(3, 4)
    const t = unityQuatToThree(q);
    // rotate three.js forward-of-Unity (0, 0, -1) by t (about y only here)
    const angle = 2 * Math.atan2(t.y, t.w);
    const fx = -Math.sin(angle),
      fz = -Math.cos(angle);
    close(fx, 3 / 5);
    close(-fz, 4 / 5); // back in Unity axes: (0.6, 0, 0.8)
  });

  it("the marker laid by its centre and arrow round-trips points", () => {
    const t = placeTarget({ x: 1, y: 0, z: 2 }, { x: 1.5, y: 0, z: 2 }); // arrow along world +x
    // Unity +z of the target points along the arrow
    const ahead = targetToWorld(t, { x: 0, y: 0, z: 1 });
    close(ahead.x, 2);
    close(ahead.z, 2);
    // Unity +x (right of the arrow, looking along it from above) is world +z
    const right = targetToWorld(t, { x: 1, y: 0, z: 0 });
    close(right.x, 1);
    close(right.z, 3);
    const back = worldToTarget(t, { x: 0.3, y: 0.1, z: -4 });
    const again = targetToWorld(t, back);
    close(again.x, 0.3);
    close(again.y, 0.1);
    close(again.z, -4);
    expect(() => placeTarget({ x: 0, y: 0, z: 0 }, { x: 0.01, y: 0, z: 0 })).toThrow(/5 cm/);
  });
});

describe("frames: the map (ROS, REP 103)", () => {
  it("a Unity pose in ROS axes: position (z, −x, y), ROS yaw = −Unity yaw", () => {
    const q = facing({ x: 1, y: 0, z: 2 }, { x: 3, y: 0, z: 2 }); // Unity yaw +90: faces +x (right)
    const m = targetToMap({ x: 1, y: 0, z: 2 }, q);
    close(m.position.x, 2);
    close(m.position.y, -1);
    close(m.position.z, 0);
    close(rosYawDeg(m.orientation), -90);
    expect(m.orientation.w).toBeGreaterThanOrEqual(0);
  });

  it("map ← target moves and turns the pose", () => {
    const s = Math.SQRT1_2; // 90° about ROS +z
    const mapFromTarget = { translation: { x: 1, y: 2, z: 0 }, rotation: { x: 0, y: 0, z: s, w: s } };
    const q = facing({ x: 1, y: 0, z: 2 }, { x: 3, y: 0, z: 2 });
    const m = targetToMap({ x: 1, y: 0, z: 2 }, q, mapFromTarget);
    close(m.position.x, 2);
    close(m.position.y, 4);
    close(rosYawDeg(m.orientation), 0);
  });

  it("writes a PoseStamped that ros2 topic pub takes", () => {
    const yaml = poseStampedYaml("map", {
      position: { x: 1.5, y: -0, z: 0 },
      orientation: { x: 0, y: 0, z: -0.7071068, w: 0.7071068 },
    });
    expect(yaml).toBe(
      "header:\n  frame_id: map\npose:\n  position: {x: 1.5, y: 0, z: 0}\n  orientation: {x: 0, y: 0, z: -0.707107, w: 0.707107}",
    );
  });
});

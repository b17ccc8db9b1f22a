// WebXR immersive-ar (Quest 3 browser, Chrome on Android): the controller's ray or a screen tap
// points at the real floor, the image target is laid on it by pointing at the printed marker's
// centre and then at its arrow, and the scene is drawn in place over passthrough.

import { Matrix4, Quaternion, Vector3 } from "three";
import type { SceneView } from "./scene";
import { placeTarget, type TargetPlacement, type Vec3 } from "./frames";

export type XrStep = "centre" | "arrow" | "ready";

const ANCHOR_KEY = "mrpos.anchor";

export interface XrCallbacks {
  /** The floor point the pointer is on now, target frame (null: nothing hit). */
  onPointer(at: Vec3 | null): void;
  /** Trigger or screen press / release (push-to-talk after calibration). */
  onPress(down: boolean): void;
  /** Grip: the next mode, as the hand menu's buttons would. */
  onNextMode(): void;
  onStep(step: XrStep, note: string): void;
  onEnd(): void;
}

export async function arSupported(): Promise<boolean> {
  return !!navigator.xr && (await navigator.xr.isSessionSupported("immersive-ar").catch(() => false));
}

export class XrController {
  session: XRSession | null = null;
  step: XrStep = "centre";
  private floorSpace: XRReferenceSpace | null = null;
  private hitSources = new Map<XRInputSource, XRHitTestSource>();
  private centre: Vec3 | null = null;
  private placement: TargetPlacement | null = null;
  private anchor: XRAnchor | null = null;
  worldHit: Vector3 | null = null;
  private active: XRInputSource | null = null;

  constructor(
    private view: SceneView,
    private cb: XrCallbacks,
    private overlay: HTMLElement,
  ) {}

  async enter(): Promise<void> {
    if (!navigator.xr) throw new Error("this browser has no WebXR");
    const session = await navigator.xr.requestSession("immersive-ar", {
      requiredFeatures: ["local-floor"],
      optionalFeatures: ["hit-test", "anchors", "dom-overlay", "hand-tracking"], // hands: the ray and pinch of the gesture baseline
      domOverlay: { root: this.overlay },
    } as XRSessionInit);
    this.session = session;
    const r = this.view.renderer;
    r.xr.enabled = true;
    r.xr.setReferenceSpaceType("local-floor");
    await r.xr.setSession(session);
    this.floorSpace = await session.requestReferenceSpace("local-floor");
    session.addEventListener("selectstart", (e) => this.select(e as XRInputSourceEvent, true));
    session.addEventListener("selectend", (e) => this.select(e as XRInputSourceEvent, false));
    session.addEventListener("squeezestart", () => {
      if (this.step === "ready") this.cb.onNextMode();
    });
    session.addEventListener("end", () => {
      this.session = null;
      r.setAnimationLoop(null);
      r.xr.enabled = false;
      this.cb.onEnd();
    });
    session.addEventListener("inputsourceschange", () => void this.watchInputs());
    await this.watchInputs();
    this.step = "centre";
    const restored = await this.restoreAnchor();
    this.cb.onStep(this.step, restored ? "marker restored from last time" : "point at the marker's centre and press");
    r.setAnimationLoop((_t, frame) => this.frame(frame as XRFrame));
  }

  exit(): void {
    void this.session?.end();
  }

  /** Forget where the marker is and point at it again. */
  recalibrate(): void {
    this.step = "centre";
    this.centre = null;
    this.placement = null;
    this.anchor = null;
    localStorage.removeItem(ANCHOR_KEY);
    this.cb.onStep(this.step, "point at the marker's centre and press");
  }

  private async watchInputs(): Promise<void> {
    const s = this.session;
    const request = s?.requestHitTestSource?.bind(s);
    if (!s || !request) return;
    for (const src of s.inputSources) {
      if (this.hitSources.has(src) || src.targetRayMode === "gaze") continue;
      const hit = await request({ space: src.targetRaySpace })?.catch(() => undefined);
      if (hit) this.hitSources.set(src, hit);
    }
  }

  private select(e: XRInputSourceEvent, down: boolean): void {
    this.active = e.inputSource; // the hand that pressed is the one that points
    if (this.step === "ready") {
      this.cb.onPress(down);
      return;
    }
    if (!down || !this.worldHit) return;
    const p = { x: this.worldHit.x, y: this.worldHit.y, z: this.worldHit.z };
    if (this.step === "centre") {
      this.centre = p;
      this.step = "arrow";
      this.cb.onStep(this.step, "now point at the tip of the marker's arrow and press");
      return;
    }
    if (!this.centre) return;
    try {
      this.placement = placeTarget(this.centre, p);
    } catch (err) {
      this.cb.onStep(this.step, (err as Error).message);
      return;
    }
    this.view.placeTarget(this.placement.origin, this.placement.yaw);
    this.step = "ready";
    this.cb.onStep(this.step, "marker placed: choose a mode and speak");
    void this.saveAnchor(e.frame);
  }

  private frame(frame: XRFrame): void {
    if (!frame || !this.floorSpace) return;
    if (this.anchor) {
      const pose = frame.getPose(this.anchor.anchorSpace, this.floorSpace);
      if (pose) {
        const q = new Quaternion().copy(pose.transform.orientation as unknown as Quaternion);
        const yaw = 2 * Math.atan2(q.y, q.w);
        const o = pose.transform.position;
        this.view.placeTarget({ x: o.x, y: o.y, z: o.z }, yaw);
      }
    }
    this.worldHit = this.pointerHit(frame);
    const local = this.worldHit
      ? this.view.rayToFloor(this.worldHit.clone().add(new Vector3(0, 0.5, 0)), new Vector3(0, -1, 0))
      : null;
    this.cb.onPointer(this.step === "ready" ? local : null);
    this.view.render();
  }

  /** Where the controller's ray (or the tapping finger) meets the floor, XR space coordinates. */
  private pointerHit(frame: XRFrame): Vector3 | null {
    const sources = [...(this.session?.inputSources ?? [])].filter((s) => s.targetRayMode !== "gaze");
    const src =
      (this.active && sources.includes(this.active) ? this.active : null) ??
      sources.find((s) => s.handedness === "right") ??
      sources[0];
    if (!src || !this.floorSpace) return null;
    const hits = this.hitSources.get(src);
    if (hits) {
      const results = frame.getHitTestResults(hits);
      const pose = results[0]?.getPose(this.floorSpace);
      const p = pose?.transform.position;
      // Before the marker is placed the hit test finds the real floor. After, a hit counts only
      // on the marker's floor: the user points at the floor, not at a table the ray crosses.
      if (p && (!this.placement || Math.abs(p.y - this.placement.origin.y) < 0.05)) return new Vector3(p.x, p.y, p.z);
    }
    // the ray against the floor: the marker's plane once placed, else the XR floor (y = 0)
    const pose = frame.getPose(src.targetRaySpace, this.floorSpace);
    if (!pose) return null;
    const m = new Matrix4().fromArray(pose.transform.matrix);
    const origin = new Vector3().setFromMatrixPosition(m);
    const dir = new Vector3(0, 0, -1).transformDirection(m);
    const floorY = this.placement?.origin.y ?? 0;
    if (Math.abs(dir.y) < 1e-6) return null;
    const k = (floorY - origin.y) / dir.y;
    return k > 0 ? origin.addScaledVector(dir, k) : null;
  }

  private async saveAnchor(frame: XRFrame | undefined): Promise<void> {
    if (!frame?.createAnchor || !this.placement || !this.floorSpace) return;
    try {
      const o = this.placement.origin,
        half = this.placement.yaw / 2;
      const anchor = await frame.createAnchor(
        new XRRigidTransform(o, { x: 0, y: Math.sin(half), z: 0, w: Math.cos(half) }),
        this.floorSpace,
      );
      this.anchor = anchor ?? null;
      const persist = (anchor as unknown as { requestPersistentHandle?: () => Promise<string> })
        ?.requestPersistentHandle;
      if (persist) localStorage.setItem(ANCHOR_KEY, await persist.call(anchor));
    } catch {
      // anchors are optional: without them the marker is pointed at again next time
    }
  }

  private async restoreAnchor(): Promise<boolean> {
    const uuid = localStorage.getItem(ANCHOR_KEY);
    const restore = (this.session as unknown as { restorePersistentAnchor?: (id: string) => Promise<XRAnchor> })
      ?.restorePersistentAnchor;
    if (!uuid || !restore) return false;
    try {
      this.anchor = await restore.call(this.session, uuid);
      this.step = "ready";
      return true;
    } catch {
      localStorage.removeItem(ANCHOR_KEY);
      return false;
    }
  }
}

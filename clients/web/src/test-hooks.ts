// window.mrpos: what the browser tests and benchmarks read of the page — only the test build
// (vite --mode test) loads this module; the production page has no hooks.

import type { InteractionAnswer } from "./api";
import type { Vec3 } from "./frames";
import type { SceneView } from "./scene";
import type { Store } from "./store";
import type { XrController } from "./xr";

export interface Hooks {
  ready: boolean;
  speaking: boolean;
  busy: boolean;
  mode: string;
  answers: InteractionAnswer[];
  timings: { endOfSpeech: number; answered: number; drawn: number; outcome: string }[];
  project(p: Vec3): { x: number; y: number };
  drawn(): ReturnType<SceneView["drawn"]>;
  seq: number;
  xr: XrController | null;
  pointer(): Vec3 | null;
  onset: number | null; // performance.now() when the current command's voice began
  tags(): ReturnType<SceneView["tagRects"]>;
  maps: Record<string, { digest: string; cells: number; arrived: number; drawn: number }>; // performance.now() ms
  pathPoints(robotId: string): number;
  candidate(): boolean; // whether the preview beacon is shown
  asked(): number; // beacons an asked answer shows, until it is answered
  camera(): Vec3;
  renderStats(): ReturnType<SceneView["renderStats"]>;
}

export function installHooks(store: Store, view: SceneView, xr: () => XrController | null): Hooks {
  const hooks: Hooks = {
    ready: false,
    speaking: false,
    busy: false,
    mode: "off",
    answers: [],
    timings: [],
    seq: 0,
    get xr() {
      return xr();
    },
    onset: null,
    project: (p) => view.project(p),
    drawn: () => view.drawn(),
    pointer: () => store.state.pointer,
    tags: () => view.tagRects(),
    candidate: () => view.candidateShown,
    maps: {},
    asked: () => view.askedShown,
    pathPoints: (id) => view.maps.pathPoints(id),
    camera: () => ({ ...view.camera.position }),
    renderStats: () => view.renderStats(),
  };
  // subscribed after the scene: a map or an answer is drawn by the time these run
  store.subscribe((s, a) => {
    hooks.ready = s.signedIn;
    hooks.mode = s.menu.mode;
    hooks.busy = s.menu.busy;
    hooks.seq = Math.max(s.seq, s.room.seq);
    if (a.type === "speaking") {
      hooks.speaking = a.on;
      if (a.onset !== null) hooks.onset = a.onset;
    }
    if (a.type === "map")
      hooks.maps[a.robotId] = {
        digest: a.map.digest,
        cells: a.cells.length,
        arrived: a.arrived,
        drawn: performance.now(),
      };
    if (a.type === "answered" && a.answer) {
      hooks.answers.push(a.answer);
      const { endOfSpeech, at: answered } = a,
        outcome = a.answer.outcome;
      // drawn once the frame showing the answer is rendered: the scene draws at the next animation
      // frame, whose callbacks run in the order asked, the scene's first
      if (endOfSpeech !== undefined && answered !== undefined)
        requestAnimationFrame(() => hooks.timings.push({ endOfSpeech, answered, drawn: performance.now(), outcome }));
    }
  });
  (window as unknown as { mrpos: Hooks }).mrpos = hooks;
  return hooks;
}

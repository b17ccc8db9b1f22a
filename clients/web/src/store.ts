// The page's one store: the room (live or as of History's slider), the robots, their navigations,
// the pointer, the pick and the hand menu. The scene and every panel read it and subscribe to it;
// input controllers and the live stream change it only by dispatching typed actions, so that what
// a view shows is always a function of one state.

import type { ApiEvent, Beacon, InteractionAnswer, Navigation, Robot, RobotMap, Schemas, State } from "./api";

type CandidatePose = Schemas["CandidatePose"];
import type { Quat, Vec3 } from "./frames";
import { preview } from "./hand";
import type { Picked } from "./inspector";
import { Menu, type Button, type Condition } from "./menu";

export interface ClientState {
  readonly signedIn: boolean;
  /** The room as shown: live, or as of the History slider. */
  readonly room: State;
  /** The latest event this page has heard of (the stream runs ahead of the room it last read). */
  readonly seq: number;
  /** Whether the room shown is the live one (History's slider at "now"). */
  readonly live: boolean;
  readonly labelNames: Map<string, string>;
  readonly robots: Robot[];
  readonly navigations: Navigation[];
  /** The robot chosen under "Go sends" for Go and routes; undefined: the server's rule. */
  readonly robotId: string | undefined;
  /** Where a spoken command points: the floor spot under the mouse, a tap, the arrow keys or a ray. */
  readonly pointer: Vec3 | null;
  /** A spot clicked, tapped or reached with the arrow keys: hovering does not move it until a command is sent. */
  readonly pinned: boolean;
  readonly picked: Picked | null;
  /** A beacon picked with Tab is what a spoken Take, Go or Delete is for: a keyboard user points with it. */
  readonly pickedByKeyboard: boolean;
  readonly menu: Menu;
  /** Where a beacon placed by hand will stand while its heading is still to be set. */
  readonly handFrom: Vec3 | null;
  /** The route being built, as beacon ids in order. */
  readonly stops: string[];
  /** The beacons an asked answer would make, shown until it is answered or expires. */
  readonly asked: CandidatePose[];
  /** A study step shows on this device (what is said is to the experimenter), or the voice calibration runs. */
  readonly prompt: { open: boolean; calibrating: boolean };
  /** The stream's state in words: "live", "reconnecting: …", or what could not be read. */
  readonly connection: string;
}

export type Action =
  | { type: "signedIn"; room: State }
  | { type: "signedOut" }
  | { type: "room"; room: State }
  | { type: "travelled"; room: State; live: boolean }
  | { type: "robots"; robots: Robot[] }
  | { type: "navigations"; navigations: Navigation[] }
  | { type: "robotChosen"; robotId: string | undefined }
  | { type: "pointed"; at: Vec3; pin?: boolean }
  | { type: "picked"; picked: Picked | null; byKeyboard?: boolean }
  | { type: "pressed"; button: Button }
  | { type: "condition"; condition: Condition }
  | { type: "sent" }
  | { type: "answered"; answer: InteractionAnswer | null; endOfSpeech?: number; at?: number }
  | { type: "askedCleared" }
  | { type: "handFrom"; at: Vec3 | null }
  | { type: "stops"; stops: string[] }
  | { type: "prompt"; open: boolean; calibrating: boolean }
  | { type: "event"; event: ApiEvent }
  | { type: "connection"; text: string }
  | { type: "map"; robotId: string; map: RobotMap; cells: Int8Array; arrived: number }
  | { type: "speaking"; on: boolean; onset: number | null };

export const EMPTY_ROOM: State = { log: "", seq: 0, labels: [], beacons: [] };

export function initialState(): ClientState {
  return {
    signedIn: false,
    room: EMPTY_ROOM,
    seq: 0,
    live: true,
    labelNames: new Map(),
    robots: [],
    navigations: [],
    robotId: undefined,
    pointer: null,
    pinned: false,
    picked: null,
    pickedByKeyboard: false,
    menu: new Menu(),
    handFrom: null,
    stops: [],
    asked: [],
    prompt: { open: false, calibrating: false },
    connection: "",
  };
}

/** The menu after ``change``, leaving the one in the state as it was. */
function withMenu(s: ClientState, change: (m: Menu) => void): ClientState {
  const menu = Object.assign(new Menu(), s.menu);
  change(menu);
  return { ...s, menu };
}

function withRoom(s: ClientState, room: State): ClientState {
  const labelNames = new Map(room.labels.map((l) => [l.id, l.name]));
  // beacons deleted since they were added leave the route
  const live = new Set(room.beacons.map((b) => b.id));
  const stops = s.stops.every((id) => live.has(id)) ? s.stops : s.stops.filter((id) => live.has(id));
  return { ...s, room, labelNames, stops };
}

function merged(s: ClientState, beacons: Beacon[]): ClientState {
  const byId = new Map(s.room.beacons.map((b) => [b.id, b]));
  for (const b of beacons) byId.set(b.id, b);
  return withRoom(s, { ...s.room, beacons: [...byId.values()] });
}

/** The beacon a command (or a placement by hand) would make now, drawn semi-transparent; null: none. */
export function candidate(s: ClientState): { position: Vec3; rotation?: Quat } | null {
  if (s.menu.mode === "hand") return s.pointer ? preview(s.handFrom, s.pointer) : null;
  return (s.menu.mode === "add" || s.menu.mode === "place") && s.pointer ? { position: s.pointer } : null;
}

/** The state after an action: a pure function, tested without a page. */
export function reduce(s: ClientState, a: Action): ClientState {
  switch (a.type) {
    case "signedIn":
      return withRoom({ ...s, signedIn: true, live: true }, a.room);
    case "signedOut":
      return { ...s, signedIn: false };
    case "room":
      return s.live ? withRoom(s, a.room) : s; // the live room waits while History shows the past
    case "travelled":
      return withRoom({ ...s, live: a.live }, a.room);
    case "robots":
      return { ...s, robots: a.robots };
    case "navigations":
      return { ...s, navigations: a.navigations };
    case "robotChosen":
      return { ...s, robotId: a.robotId };
    case "pointed":
      return { ...s, pointer: a.at, pinned: a.pin ?? s.pinned };
    case "picked":
      return { ...s, picked: a.picked, pickedByKeyboard: (a.byKeyboard ?? false) && a.picked !== null };
    case "pressed":
      return withMenu(s, (m) => m.press(a.button));
    case "condition":
      return withMenu(s, (m) => m.setCondition(a.condition));
    case "sent":
      // the pin served this command; hovering points again
      return { ...withMenu(s, (m) => m.sent()), pinned: false };
    case "answered": {
      const next = withMenu(s, (m) => m.answered(a.answer));
      if (!a.answer) return next;
      const asked = a.answer.question ? a.answer.candidates : [];
      const made = a.answer.outcome === "created" || a.answer.outcome === "moved";
      // drawn at once, before the stream's events bring the room again
      return made && s.live ? merged({ ...next, asked }, a.answer.beacons) : { ...next, asked };
    }
    case "askedCleared":
      return { ...s, asked: [] };
    case "handFrom":
      return { ...s, handFrom: a.at };
    case "stops":
      return { ...s, stops: a.stops };
    case "prompt":
      return { ...s, prompt: { open: a.open, calibrating: a.calibrating } };
    case "event":
      return { ...s, seq: Math.max(s.seq, a.event.seq) };
    case "connection":
      return { ...s, connection: a.text };
    case "map":
    case "speaking":
      return s; // news for subscribers (the scene, the panels, test hooks), nothing kept
  }
}

export type Listener = (state: ClientState, action: Action, before: ClientState) => void;

export class Store {
  private current = initialState();
  private listeners: Listener[] = [];

  get state(): ClientState {
    return this.current;
  }

  private queue: Action[] = [];
  private dispatching = false;

  /** Applies ``action`` and tells every listener. An action dispatched by a listener waits until
   * every listener has heard the one before it: each hears each action once, in order. */
  dispatch(action: Action): void {
    this.queue.push(action);
    if (this.dispatching) return;
    this.dispatching = true;
    try {
      for (let next = this.queue.shift(); next; next = this.queue.shift()) {
        const before = this.current;
        this.current = reduce(before, next);
        for (const l of this.listeners) l(this.current, next, before);
      }
    } finally {
      this.dispatching = false;
      this.queue = [];
    }
  }

  /** ``listener`` hears every action after it is applied; the returned function unsubscribes. */
  subscribe(listener: Listener): () => void {
    this.listeners.push(listener);
    return () => {
      this.listeners = this.listeners.filter((l) => l !== listener);
    };
  }
}

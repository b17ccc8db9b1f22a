// The MRPoS HTTP API, with the token in a header and RFC 9457 problems as errors.

import type { Quat, Vec3 } from "./frames";
import type { PointerSample } from "./sampler";
import type { components } from "./contract";

// The wire types are generated from the server's OpenAPI document (ops/web-contract.sh): one
// definition, the server's; the tests fail when src/contract.ts is out of date.
export type Schemas = components["schemas"];
export type Label = Schemas["Label"];
export type Beacon = Schemas["Beacon"];
export type State = Schemas["State"];
export type ApiEvent = Schemas["Event"];
export type Navigation = Schemas["Navigation"];
export type Robot = Schemas["Robot"];
export type RobotMapInfo = Schemas["RobotMapInfo"];
export type RobotMap = Schemas["RobotMap"];
export type RobotPath = Schemas["RobotPath"];
export type InteractionAnswer = Schemas["InteractionResult"];
export type UndoResult = Schemas["UndoResult"];
export type EventPage = Schemas["EventPage"];
export type Problem = Schemas["Problem"];
export type Trial = Schemas["Trial"];
export type Study = Schemas["Study"];
export type Sheet = Schemas["Sheet"];
export type Me = Schemas["Me"];
export type Participant = Schemas["Participant"];
export type Capture = NonNullable<Schemas["InteractionRequest"]["capture"]>;

export class ApiError extends Error {
  constructor(
    readonly status: number,
    readonly problem: Problem | null,
    message: string,
  ) {
    super(message);
  }
}

export type Fetch = typeof fetch;

export class Api {
  constructor(
    readonly base: string,
    private token: string,
    private fetcher: Fetch = fetch.bind(globalThis),
  ) {}

  setToken(token: string): void {
    this.token = token;
  }
  get authorization(): string {
    return `Bearer ${this.token}`;
  }

  async request<T>(method: string, path: string, body?: unknown, headers: Record<string, string> = {}): Promise<T> {
    const init: RequestInit = { method, headers: { Authorization: this.authorization, ...headers } };
    if (body instanceof FormData) init.body = body;
    else if (body !== undefined) {
      init.body = JSON.stringify(body);
      (init.headers as Record<string, string>)["Content-Type"] = "application/json";
    }
    let r: Response;
    try {
      r = await this.fetcher(this.base + path, init);
    } catch (e) {
      throw new ApiError(
        0,
        null,
        `the server at ${this.base || location.origin} cannot be reached (${(e as Error).message})`,
      );
    }
    const type = r.headers.get("content-type") || "";
    const data = type.includes("json") ? await r.json() : type.includes("zip") ? await r.blob() : await r.text();
    if (!r.ok) {
      const p = typeof data === "object" && data && "detail" in data ? (data as Problem) : null;
      // the problem's detail is written for people; its title is only HTTP's reason phrase
      throw new ApiError(r.status, p, p ? String(p.detail || p.title) : `the server answered ${r.status}`);
    }
    return data as T;
  }

  state(at?: number) {
    return this.request<State>("GET", at === undefined ? "/v1/state" : `/v1/state?at=${at}`);
  }
  events(after = 0, limit = 100) {
    return this.request<EventPage>("GET", `/v1/events?after=${after}&limit=${limit}`);
  }
  undoLatest() {
    return this.request<UndoResult>("POST", "/v1/undo");
  }
  undoEvent(seq: number) {
    return this.request<UndoResult>("POST", `/v1/events/${seq}/undo`);
  }
  robots() {
    return this.request<Robot[]>("GET", "/v1/robots");
  }
  /** placedIn: placed by hand, the gesture's seconds (a study's generation time). */
  placeBeacon(position: Vec3, rotation: Quat, placedIn?: number) {
    return this.request<Beacon>("POST", "/v1/beacons", {
      position,
      rotation,
      ...(placedIn === undefined ? {} : { placed_in_s: placedIn }),
    });
  }
  moveBeacon(id: string, position: Vec3, rotation: Quat, placedIn?: number) {
    return this.request<Beacon>("PATCH", `/v1/beacons/${id}`, {
      position,
      rotation,
      ...(placedIn === undefined ? {} : { placed_in_s: placedIn }),
    });
  }
  me() {
    return this.request<Me>("GET", "/v1/me");
  }
  studies() {
    return this.request<Study[]>("GET", "/v1/studies");
  }
  paperStudy() {
    return this.request<Schemas["Preset"]>("GET", "/v1/studies/presets/paper");
  }
  createStudy(body: Schemas["Preset"]) {
    return this.request<Study>("POST", "/v1/studies", body);
  }
  register(studyId: string, code: string) {
    return this.request<Schemas["Participant"]>("POST", `/v1/studies/${studyId}/participants`, { code });
  }
  trials(studyId: string) {
    return this.request<Trial[]>("GET", `/v1/studies/${studyId}/trials`);
  }
  startTrial(studyId: string, body: Schemas["TrialCreate"]) {
    return this.request<Trial>("POST", `/v1/studies/${studyId}/trials`, body);
  }
  trial(id: string) {
    return this.request<Trial>("GET", `/v1/trials/${id}`);
  }
  answerSheet(studyId: string, body: Schemas["QuestionnaireCreate"]) {
    return this.request<Sheet>("POST", `/v1/studies/${studyId}/questionnaires`, body);
  }
  /** The study's report as a zip (admins). */
  report(studyId: string) {
    return this.request<Blob>("GET", `/v1/studies/${studyId}/report`);
  }
  currentTrial() {
    return this.request<Trial | null>("GET", "/v1/trials/current");
  }
  /** restore (the experimenter's): the room goes back to how the trial's start found it. */
  endTrial(id: string, restore = false) {
    return this.request<Trial>("POST", `/v1/trials/${id}/end`, restore ? { restore } : undefined);
  }
  /** The experimenter sends a step to the participant's device. */
  sendPrompt(studyId: string, body: Schemas["PromptCreate"]) {
    return this.request<Schemas["Prompt"]>("POST", `/v1/studies/${studyId}/prompts`, body);
  }
  /** What this device is to show now (null: nothing). */
  currentPrompt() {
    return this.request<Schemas["Shown"] | null>("GET", "/v1/prompts/current");
  }
  promptDone(seq: number) {
    return this.request<Schemas["Prompt"]>("POST", `/v1/prompts/${seq}/done`);
  }
  /** What the recogniser hears, and nothing more (the voice calibration). */
  stt(wav: ArrayBuffer) {
    const form = new FormData();
    form.append("audio", new Blob([wav], { type: "audio/wav" }), "say.wav");
    return this.request<Schemas["Transcription"]>("POST", "/v1/stt", form);
  }
  consent(studyId: string, code: string, version: string) {
    return this.request<Schemas["Consent"]>(
      "POST",
      `/v1/studies/${studyId}/participants/${encodeURIComponent(code)}/consent`,
      { version },
    );
  }
  robotMap(robotId: string) {
    return this.request<RobotMap>("GET", `/v1/robots/${encodeURIComponent(robotId)}/map`);
  }
  navigations() {
    return this.request<Navigation[]>("GET", "/v1/navigations");
  }
  cancel(id: string) {
    return this.request<Navigation>("POST", `/v1/navigations/${id}/cancel`);
  }
  /** robotId undefined: the server's rule (the nearest free robot). */
  go(beaconId: string, robotId?: string) {
    return this.request<Navigation>("POST", `/v1/beacons/${beaconId}/go`, robotId ? { robot_id: robotId } : {});
  }
  route(beaconIds: string[], robotId?: string) {
    return this.request<Navigation>("POST", "/v1/routes", {
      beacon_ids: beaconIds,
      ...(robotId ? { robot_id: robotId } : {}),
    });
  }

  interact(
    wav: ArrayBuffer,
    request: {
      mode: string;
      pointer: PointerSample[];
      beacon_id?: string;
      dry_run?: boolean;
      robot_id?: string;
      capture?: Capture;
    },
    key: string,
  ) {
    const form = new FormData();
    form.append("audio", new Blob([wav], { type: "audio/wav" }), "command.wav");
    form.append("request", JSON.stringify(request));
    return this.request<InteractionAnswer>("POST", "/v1/interactions", form, { "Idempotency-Key": key });
  }
  /** The Yes or No of an asked answer. */
  answerQuestion(id: string, answer: "yes" | "no") {
    return this.request<InteractionAnswer>(
      "POST",
      `/v1/interactions/questions/${id}`,
      { answer },
      { "Idempotency-Key": crypto.randomUUID() },
    );
  }
}

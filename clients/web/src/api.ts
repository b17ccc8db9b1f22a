// The MRPoS HTTP API, with the token in a header and RFC 9457 problems as errors.

import createClient, { type Client } from "openapi-fetch";
import type { Quat, Vec3 } from "./frames";
import type { components, paths } from "./contract";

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

/** What the client sends its requests through: fetch, or a test's stand-in. */
export type Fetch = (input: Request) => Promise<Response>;

/** A reply as openapi-fetch gives it: the typed body, or the problem, and the response. */
interface Reply<T> {
  data?: T;
  error?: unknown;
  response: Response;
}

/** A spoken command's request, as the server's schema says (its defaults filled in by the caller). */
export type InteractionRequest = Schemas["InteractionRequest"];
export type DraftRequest = Schemas["DraftRequest"];

export class Api {
  private readonly client: Client<paths>;

  constructor(
    readonly base: string,
    private token: string,
    fetcher: Fetch = (request) => fetch(request),
  ) {
    // every path, method, parameter, body and reply below is checked by tsc against the paths
    // generated from the server's OpenAPI document (src/contract.ts)
    this.client = createClient<paths>({ baseUrl: base || here(), fetch: fetcher });
    this.client.use({
      onRequest: ({ request }) => {
        request.headers.set("Authorization", this.authorization);
        return request;
      },
    });
  }

  setToken(token: string): void {
    this.token = token;
  }
  get authorization(): string {
    return `Bearer ${this.token}`;
  }

  /** The reply's body, or an ApiError whose message is the problem's detail (a sentence, written
   * for people), never HTTP's reason phrase; a server not reached says so. */
  private async answer<T>(call: Promise<Reply<T>>): Promise<T> {
    let r: Reply<T>;
    try {
      r = await call;
    } catch (e) {
      const where = this.base || here();
      throw new ApiError(0, null, `the server at ${where} cannot be reached (${(e as Error).message})`);
    }
    if (!r.response.ok) {
      const e = r.error;
      const p = typeof e === "object" && e && "detail" in e ? (e as Problem) : null;
      throw new ApiError(
        r.response.status,
        p,
        p ? String(p.detail || p.title) : `the server answered ${r.response.status}`,
      );
    }
    return r.data as T;
  }

  state(at?: number) {
    return this.answer(this.client.GET("/v1/state", { params: { query: at === undefined ? {} : { at } } }));
  }
  events(after = 0, limit = 100) {
    return this.answer(this.client.GET("/v1/events", { params: { query: { after, limit } } }));
  }
  undoLatest() {
    return this.answer(this.client.POST("/v1/undo"));
  }
  undoEvent(seq: number) {
    return this.answer(this.client.POST("/v1/events/{seq}/undo", { params: { path: { seq } } }));
  }
  robots() {
    return this.answer(this.client.GET("/v1/robots"));
  }
  /** placedIn: placed by hand, the gesture's seconds (a study's generation time). */
  placeBeacon(position: Vec3, rotation: Quat, placedIn?: number) {
    const placed = placedIn === undefined ? {} : { placed_in_s: placedIn };
    return this.answer(this.client.POST("/v1/beacons", { body: { position, rotation, ...placed } }));
  }
  moveBeacon(id: string, position: Vec3, rotation: Quat, placedIn?: number) {
    const placed = placedIn === undefined ? {} : { placed_in_s: placedIn };
    return this.answer(
      this.client.PATCH("/v1/beacons/{beacon_id}", {
        params: { path: { beacon_id: id }, header: {} },
        body: { position, rotation, ...placed },
      }),
    );
  }
  me() {
    return this.answer(this.client.GET("/v1/me"));
  }
  studies() {
    return this.answer(this.client.GET("/v1/studies"));
  }
  paperStudy() {
    return this.answer(this.client.GET("/v1/studies/presets/paper"));
  }
  createStudy(body: Schemas["StudyCreate"]) {
    return this.answer(this.client.POST("/v1/studies", { body }));
  }
  register(studyId: string, code: string) {
    return this.answer(
      this.client.POST("/v1/studies/{study_id}/participants", {
        params: { path: { study_id: studyId } },
        body: { code },
      }),
    );
  }
  trials(studyId: string) {
    return this.answer(this.client.GET("/v1/studies/{study_id}/trials", { params: { path: { study_id: studyId } } }));
  }
  startTrial(studyId: string, body: Schemas["TrialCreate"]) {
    return this.answer(
      this.client.POST("/v1/studies/{study_id}/trials", { params: { path: { study_id: studyId } }, body }),
    );
  }
  trial(id: string) {
    return this.answer(this.client.GET("/v1/trials/{trial_id}", { params: { path: { trial_id: id } } }));
  }
  answerSheet(studyId: string, body: Schemas["QuestionnaireCreate"]) {
    return this.answer(
      this.client.POST("/v1/studies/{study_id}/questionnaires", { params: { path: { study_id: studyId } }, body }),
    );
  }
  /** The study's report as a zip (admins). */
  report(studyId: string) {
    return this.answer(
      this.client.GET("/v1/studies/{study_id}/report", { params: { path: { study_id: studyId } }, parseAs: "blob" }),
    );
  }
  currentTrial() {
    return this.answer(this.client.GET("/v1/trials/current"));
  }
  /** restore (the experimenter's): the room goes back to how the trial's start found it. */
  endTrial(id: string, restore = false) {
    return this.answer(
      this.client.POST("/v1/trials/{trial_id}/end", {
        params: { path: { trial_id: id } },
        ...(restore ? { body: { restore } } : {}),
      }),
    );
  }
  /** The experimenter sends a step to the participant's device. */
  sendPrompt(studyId: string, body: Schemas["PromptCreate"]) {
    return this.answer(
      this.client.POST("/v1/studies/{study_id}/prompts", { params: { path: { study_id: studyId } }, body }),
    );
  }
  /** What this device is to show now (null: nothing). */
  currentPrompt() {
    return this.answer(this.client.GET("/v1/prompts/current"));
  }
  promptDone(seq: number) {
    return this.answer(this.client.POST("/v1/prompts/{seq}/done", { params: { path: { seq } } }));
  }
  /** What the recogniser hears, and nothing more (the voice calibration). */
  stt(wav: ArrayBuffer) {
    return this.answer(
      this.client.POST("/v1/stt", { body: wavBody(wav), bodySerializer: (b) => multipart(b, "say.wav") }),
    );
  }
  consent(studyId: string, code: string, version: string) {
    return this.answer(
      this.client.POST("/v1/studies/{study_id}/participants/{code}/consent", {
        params: { path: { study_id: studyId, code } },
        body: { version },
      }),
    );
  }
  robotMap(robotId: string) {
    return this.answer(this.client.GET("/v1/robots/{robot_id}/map", { params: { path: { robot_id: robotId } } }));
  }
  navigations() {
    return this.answer(this.client.GET("/v1/navigations"));
  }
  cancel(id: string) {
    return this.answer(
      this.client.POST("/v1/navigations/{navigation_id}/cancel", { params: { path: { navigation_id: id } } }),
    );
  }
  /** robotId undefined: the server's rule (the nearest free robot). */
  go(beaconId: string, robotId?: string) {
    return this.answer(
      this.client.POST("/v1/beacons/{beacon_id}/go", {
        params: { path: { beacon_id: beaconId } },
        body: robotId ? { robot_id: robotId } : {},
      }),
    );
  }
  route(beaconIds: string[], robotId?: string) {
    return this.answer(
      this.client.POST("/v1/routes", { body: { beacon_ids: beaconIds, ...(robotId ? { robot_id: robotId } : {}) } }),
    );
  }

  interact(wav: ArrayBuffer, request: InteractionRequest, key: string) {
    return this.answer(
      this.client.POST("/v1/interactions", {
        params: { header: { "Idempotency-Key": key } },
        body: { ...wavBody(wav), request: JSON.stringify(request) },
        bodySerializer: (b) => multipart(b, "command.wav"),
      }),
    );
  }
  /** The command so far, heard while its voice pauses (nothing is recorded): its id goes with the
   * command, which the server answers from this hearing if only silence followed. */
  draft(wav: ArrayBuffer, request: DraftRequest) {
    return this.answer(
      this.client.POST("/v1/interactions/drafts", {
        body: { ...wavBody(wav), request: JSON.stringify(request) },
        bodySerializer: (b) => multipart(b, "so-far.wav"),
      }),
    );
  }
  /** The Yes or No of an asked answer. */
  answerQuestion(id: string, answer: "yes" | "no") {
    return this.answer(
      this.client.POST("/v1/interactions/questions/{question_id}", {
        params: { path: { question_id: id }, header: { "Idempotency-Key": crypto.randomUUID() } },
        body: { answer },
      }),
    );
  }
}

/** The page's own origin ("" outside a page: the unit tests name a base). */
function here(): string {
  return typeof location === "undefined" ? "" : location.origin;
}

/** The generated schema types a file part as a string (OpenAPI's "format: binary"); the WAV goes
 * in that field as a Blob, and multipart() sends it as the file it is. */
function wavBody(wav: ArrayBuffer): { audio: string } {
  return { audio: new Blob([wav], { type: "audio/wav" }) as unknown as string };
}

function multipart(body: Record<string, unknown>, filename: string): FormData {
  const form = new FormData();
  for (const [name, value] of Object.entries(body)) {
    if (value instanceof Blob) form.append(name, value, filename);
    else form.append(name, String(value));
  }
  return form;
}

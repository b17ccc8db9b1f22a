// The MRPoS HTTP API, with the token in a header and RFC 9457 problems as errors.

import type { PointerSample } from "./sampler";
import type { Quat, RosTransform, Vec3 } from "./frames";

export interface Label { id: string; name: string; aliases: string[]; position: Vec3; version: number }
export interface Beacon { id: string; position: Vec3; rotation: Quat; label_id: string | null; version: number; created_by: string }
export interface State { seq: number; labels: Label[]; beacons: Beacon[] }
export interface ApiEvent {
  seq: number; stream_id: string; type: string; payload: Record<string, unknown>;
  metadata: { actor: { name: string; role: string }; recorded_at: string; undoes: number | null; correlation_id: string | null; idempotency_key: string | null };
}
export interface Navigation {
  id: string; beacon_id: string; robot_id: string | null; status: string; cancel_requested: boolean;
  feedback: Record<string, number> | null; error_msg: string | null; updated_seq: number;
}
export interface RobotMapInfo {
  digest: string; frame_id: string; resolution: number; width: number; height: number;
  origin: { x: number; y: number; yaw: number }; map_from_target: RosTransform; age_s: number;
}
export interface RobotMap extends RobotMapInfo { robot_id: string; encoding: string; data: string }
export interface RobotPath { frame_id: string; poses: { x: number; y: number }[]; age_s: number }
export interface Robot {
  robot_id: string; pose: { position: Vec3; rotation: Quat }; age_s: number; stale: boolean;
  navigation: Navigation | null; map: RobotMapInfo | null; path: RobotPath | null;
}
export interface InteractionAnswer {
  mode: string; outcome: string; reason: string | null; transcript: string; labels: string[];
  beacons: Beacon[]; candidates: { position: Vec3; rotation: Quat; label: string }[];
  navigation: Navigation | null; timing: Record<string, number>; notes: string[];
}
export interface UndoResult { undone: number[]; events: ApiEvent[] }
export interface Problem { type: string; title: string; status: number; detail: string }

export class ApiError extends Error {
  constructor(readonly status: number, readonly problem: Problem | null, message: string) { super(message); }
}

export type Fetch = typeof fetch;

export class Api {
  constructor(readonly base: string, private token: string, private fetcher: Fetch = fetch.bind(globalThis)) {}

  setToken(token: string): void { this.token = token; }
  get authorization(): string { return `Bearer ${this.token}`; }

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
      throw new ApiError(0, null, `the server at ${this.base || location.origin} cannot be reached (${(e as Error).message})`);
    }
    const type = r.headers.get("content-type") || "";
    const data = type.includes("json") ? await r.json() : await r.text();
    if (!r.ok) {
      const p = typeof data === "object" && data && "detail" in data ? (data as Problem) : null;
      throw new ApiError(r.status, p, p ? `${p.title}: ${p.detail}` : `HTTP ${r.status}`);
    }
    return data as T;
  }

  state(at?: number) { return this.request<State>("GET", at === undefined ? "/v1/state" : `/v1/state?at=${at}`); }
  events(after = 0, limit = 100) {
    return this.request<{ events: ApiEvent[]; head: number; next_after: number | null }>("GET", `/v1/events?after=${after}&limit=${limit}`);
  }
  undoLatest() { return this.request<UndoResult>("POST", "/v1/undo"); }
  undoEvent(seq: number) { return this.request<UndoResult>("POST", `/v1/events/${seq}/undo`); }
  robots() { return this.request<Robot[]>("GET", "/v1/robots"); }
  robotMap(robotId: string) { return this.request<RobotMap>("GET", `/v1/robots/${encodeURIComponent(robotId)}/map`); }
  navigations() { return this.request<Navigation[]>("GET", "/v1/navigations"); }
  cancel(id: string) { return this.request<Navigation>("POST", `/v1/navigations/${id}/cancel`); }

  interact(wav: ArrayBuffer, request: { mode: string; pointer: PointerSample[]; beacon_id?: string; dry_run?: boolean }, key: string) {
    const form = new FormData();
    form.append("audio", new Blob([wav], { type: "audio/wav" }), "command.wav");
    form.append("request", JSON.stringify(request));
    return this.request<InteractionAnswer>("POST", "/v1/interactions", form, { "Idempotency-Key": key });
  }
}

// Follows /v1/events/stream with fetch and a stream reader, resuming after the last event seen.

import { SseParser } from "./sse";
import type { Api, ApiEvent } from "./api";

export interface FollowOptions {
  after: number;
  onEvent: (e: ApiEvent) => void;
  onStatus?: (connected: boolean, why?: string) => void;
  signal: AbortSignal;
  fetcher?: typeof fetch;
  retryS?: number;
}

/** Runs until ``signal`` aborts; reconnects with backoff, never replays an event already seen. */
export async function follow(api: Api, o: FollowOptions): Promise<void> {
  const get = o.fetcher ?? fetch.bind(globalThis);
  let after = o.after;
  let wait = o.retryS ?? 0.5;
  while (!o.signal.aborted) {
    try {
      const r = await get(`${api.base}/v1/events/stream?after=${after}`, {
        headers: { Authorization: api.authorization, Accept: "text/event-stream" },
        signal: o.signal,
      });
      if (r.status === 401 || r.status === 403) {
        o.onStatus?.(false, `the token was refused (${r.status})`);
        return;
      }
      if (!r.ok || !r.body) throw new Error(`HTTP ${r.status}`);
      o.onStatus?.(true);
      wait = o.retryS ?? 0.5;
      const reader = r.body.getReader();
      const decoder = new TextDecoder();
      const parser = new SseParser();
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        for (const ev of parser.push(decoder.decode(value, { stream: true }))) {
          const seq = ev.id ? Number(ev.id) : NaN;
          if (!Number.isFinite(seq) || seq <= after) continue;
          after = seq;
          o.onEvent(JSON.parse(ev.data) as ApiEvent);
        }
      }
      throw new Error("the stream ended");
    } catch (e) {
      if (o.signal.aborted) return;
      o.onStatus?.(false, (e as Error).message);
      await new Promise((res) => setTimeout(res, wait * 1000));
      wait = Math.min(wait * 2, 8);
    }
  }
}

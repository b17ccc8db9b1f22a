// The live room: the event stream followed from the room's seq, the room read again after a burst
// of events, the robots polled, and a robot's map fetched when its digest changes — all into the store.

import { decodeCells } from "./robotmap";
import type { PanelContext } from "./context";
import { follow } from "./stream";

const ROBOT_POLL_MS = 200;
const BURST_MS = 15; // an Add of three beacons is three events: one state read for them

export class Live {
  private stream: AbortController | null = null;
  private refreshTimer: number | undefined;
  private maps = new Map<string, string>(); // robot id -> the digest fetched (or being fetched)

  constructor(
    private ctx: PanelContext,
    private refused: () => void,
  ) {}

  start(): void {
    this.stop();
    const { store, api } = this.ctx;
    const stream = (this.stream = new AbortController());
    void follow(api, {
      after: store.state.room.seq,
      signal: stream.signal,
      onEvent: (event) => {
        store.dispatch({ type: "event", event });
        if (!store.state.live) return;
        window.clearTimeout(this.refreshTimer);
        this.refreshTimer = window.setTimeout(() => void this.refresh(), BURST_MS);
      },
      onStatus: (ok, why) => {
        store.dispatch({ type: "connection", text: ok ? "live" : `reconnecting: ${why ?? ""}` });
        if (why?.includes("refused")) this.refused();
      },
    });
    void this.pollRobots(stream.signal);
  }

  stop(): void {
    this.stream?.abort();
    this.stream = null;
  }

  private async refresh(): Promise<void> {
    try {
      this.ctx.store.dispatch({ type: "room", room: await this.ctx.api.state() });
    } catch (e) {
      this.ctx.store.dispatch({ type: "connection", text: (e as Error).message });
    }
  }

  private async pollRobots(signal: AbortSignal): Promise<void> {
    while (!signal.aborted) {
      try {
        const robots = await this.ctx.api.robots();
        this.ctx.store.dispatch({ type: "robots", robots });
        for (const r of robots)
          if (r.map && this.maps.get(r.robot_id) !== r.map.digest) void this.fetchMap(r.robot_id, r.map.digest);
      } catch {
        /* the next poll tries again */
      }
      await new Promise((r) => setTimeout(r, ROBOT_POLL_MS));
    }
  }

  /** A map is fetched only when its digest changes; plans come with the robot list. */
  private async fetchMap(robotId: string, digest: string): Promise<void> {
    this.maps.set(robotId, digest);
    try {
      const map = await this.ctx.api.robotMap(robotId);
      const arrived = performance.now();
      const cells = await decodeCells(map.data);
      this.ctx.store.dispatch({ type: "map", robotId, map, cells, arrived });
      this.maps.set(robotId, map.digest);
    } catch (e) {
      this.maps.delete(robotId); // the next poll tries again
      this.ctx.store.dispatch({
        type: "connection",
        text: `the map of ${robotId} could not be drawn: ${(e as Error).message}`,
      });
    }
  }
}

// Run by bench/web_client.py: how fast the scene draws a robot's map once it arrives (400 x 400
// cells), and, while the camera orbits a room of 50, 200 and 1,000 beacons (dragged with the mouse
// through three.js's OrbitControls, in headless Chromium; the renderer is named), the page's own
// JavaScript per frame (the instances' sync and the tags' layout: User Timing measures the page
// makes under ?frame-timing), three.js's draw calls apart, and the frame time. Prints tables.
// (Before 2026-12-18 the drag's every move was a Playwright round trip and its first 10 frames were
// dropped; the moves are now sent in the page, once a frame, and every frame of a drag counts.)

import { test } from "vitest";
import { deflateSync } from "node:zlib";
import { TOKEN, URL_, api, launch, open, ready } from "../e2e/harness";

const ADMIN = process.env.MRPOS_ADMIN_TOKEN ?? "";
const MAPS = 12,
  WARMUP = 2,
  ROOMS = [50, 200, 1000]; // beacons orbited

function quantile(xs: number[], q: number): number {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.ceil(q * s.length) - 1)];
}
const row = (name: string, xs: number[], unit = "ms") =>
  `| ${name} | ${xs.length} | ${quantile(xs, 0.5).toFixed(1)} ${unit} | ${quantile(xs, 0.95).toFixed(1)} ${unit} | ${Math.max(...xs).toFixed(1)} ${unit} |`;

async function asRobot(method: string, path: string, body: unknown): Promise<any> {
  const r = await fetch(URL_ + path, {
    method,
    headers: { Authorization: `Bearer ${ADMIN}`, "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  if (!r.ok) throw new Error(`${method} ${path}: ${r.status} ${await r.text()}`);
  return r.status === 204 ? null : r.json();
}

/** A 400 x 400 map at 5 cm: walls round a 20 m room and ``k`` pillars, the rest free. */
function roomMap(k: number): string {
  const n = 400,
    cells = new Int8Array(n * n);
  for (let r = 0; r < n; r++)
    for (let c = 0; c < n; c++) {
      const wall = r < 4 || c < 4 || r >= n - 4 || c >= n - 4;
      const pillar = (r + 7 * k) % 60 < 8 && (c + 11 * k) % 70 < 8;
      cells[r * n + c] = wall || pillar ? 100 : r > 380 ? -1 : 0;
    }
  return Buffer.from(deflateSync(Buffer.from(cells.buffer))).toString("base64");
}

test("map drawn after its arrival; the page's work per frame while orbiting 50, 200 and 1,000 beacons", async () => {
  const browser = await launch();
  const lines = ["| measure | n | median | p95 | max |", "|---|---|---|---|---|"];
  try {
    const page = await open(browser, "?frame-timing", TOKEN);
    await ready(page);
    const renderer = await page.evaluate(() => {
      const gl = document.createElement("canvas").getContext("webgl2") as WebGL2RenderingContext;
      const info = gl.getExtension("WEBGL_debug_renderer_info");
      return info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : String(gl.getParameter(gl.RENDERER));
    });
    await asRobot("POST", "/v1/robots/bench-robot/pose", {
      position: { x: 0, y: 0, z: 0 },
      rotation: { x: 0, y: 0, z: 0, w: 1 },
    });
    const drawn: number[] = [],
      sentToDrawn: number[] = [];
    for (let i = 0; i < MAPS + WARMUP; i++) {
      const body = {
        resolution: 0.05,
        width: 400,
        height: 400,
        origin: { x: -10, y: -10, yaw: 0 },
        data: roomMap(i),
        map_from_target: { translation: { x: 0, y: 0, z: 0 }, rotation: { x: 0, y: 0, z: 0, w: 1 } },
      };
      const sent = Date.now();
      const { digest } = await asRobot("PUT", "/v1/robots/bench-robot/map", body);
      await page.waitForFunction((d) => (window as any).mrpos.maps["bench-robot"]?.digest === d, digest, {
        polling: 5,
        timeout: 20_000,
      });
      const m = await page.evaluate(() => (window as any).mrpos.maps["bench-robot"]);
      if (i >= WARMUP) {
        drawn.push(m.drawn - m.arrived);
        sentToDrawn.push(Date.now() - sent);
      }
    }
    lines.push(row("400 x 400 map: arrived -> decoded, laid and rendered", drawn));
    lines.push(row("400 x 400 map: sent by the robot side -> drawn (the page polls robots at 5 Hz)", sentToDrawn));
    const labels = await api<any[]>("GET", "/v1/labels");
    let made = 0;
    for (const room of ROOMS) {
      for (; made < room; made++) {
        // a grid filling the demo room's floor, 0.2 m apart at 1,000
        const side = Math.ceil(Math.sqrt(room));
        await api("POST", "/v1/beacons", {
          position: { x: -2.8 + (made % side) * (5.6 / side), y: 0, z: -1.5 + Math.floor(made / side) * (4.5 / side) },
          label_id: labels[made % labels.length].id,
        });
      }
      await page.waitForFunction((n) => (window as any).mrpos.drawn().beacons.length >= n, room, { timeout: 60_000 });
      await page.evaluate(() => performance.clearMeasures());
      // frames while the mouse drags the camera round: rAF gaps, as the user sees them. The button is
      // pressed through CDP; the moves are sent in the page, one a frame as a 60 Hz mouse sends them:
      // a round trip from this process per move would load the two cores being measured.
      const gaps: number[] = [];
      for (let k = 0; k < 4; k++) {
        await page.mouse.move(700, 450);
        await page.mouse.down();
        gaps.push(
          ...(await page.evaluate(
            ([x1, y1]) =>
              new Promise<number[]>((done) => {
                const canvas = document.getElementById("scene")!,
                  frames: number[] = [],
                  steps = 90;
                const tick = (t: number) => {
                  frames.push(t);
                  const i = frames.length,
                    x = 700 + ((x1 - 700) * i) / steps,
                    y = 450 + ((y1 - 450) * i) / steps;
                  canvas.dispatchEvent(
                    new PointerEvent("pointermove", {
                      clientX: x,
                      clientY: y,
                      pointerId: 1,
                      pointerType: "mouse",
                      isPrimary: true,
                      buttons: 1,
                      bubbles: true,
                    }),
                  );
                  if (i < steps) requestAnimationFrame(tick);
                  else done(frames.slice(1).map((f, j) => f - frames[j]));
                };
                requestAnimationFrame(tick);
              }),
            [k % 2 ? 500 : 1100, k % 2 ? 420 : 480],
          )),
        );
        await page.mouse.up();
      }
      const [ours, draw] = await page.evaluate(() =>
        ["mrpos:frame-ours", "mrpos:frame-draw"].map((n) => performance.getEntriesByName(n).map((e) => e.duration)),
      );
      const what = `orbiting ${room} beacons + 6 places + the map`;
      lines.push(row(`${what}: the page's own JS per frame (sync + tag layout)`, ours));
      lines.push(row(`${what}: three.js's draw calls per frame (rasteriser behind them)`, draw));
      lines.push(row(`${what}: frame time (4 drags of 90 frames)`, gaps));
      // rAF gaps come in whole 60 Hz intervals: the share on time says more than a quantile can
      const onTime = gaps.filter((g) => g < 20).length;
      lines.push(
        `| ${what}: frames one interval after the last | ${gaps.length} | ${((100 * onTime) / gaps.length).toFixed(0)} % | | |`,
      );
    }
    console.log(`\nscene (Chromium headless, renderer: ${renderer})\n${lines.join("\n")}`);
  } finally {
    await browser.close();
    for (const b of await api<any[]>("GET", "/v1/beacons")) await api("DELETE", `/v1/beacons/${b.id}`);
  }
});

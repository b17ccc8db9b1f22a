import { describe, expect, it } from "vitest";
import { Api, ApiError } from "../src/api";
import { follow } from "../src/stream";

function reply(status: number, body: unknown, type = "application/json") {
  return new Response(typeof body === "string" ? body : JSON.stringify(body), {
    status,
    headers: { "content-type": type },
  });
}

describe("api client", () => {
  it("sends the token in a header and turns problems into ApiError", async () => {
    const seen: Request[] = [];
    const api = new Api("http://x", "tok", async (request) => {
      seen.push(request);
      return reply(
        412,
        {
          type: "urn:mrpos:problem:precondition-failed",
          title: "Precondition failed",
          status: 412,
          detail: "stale version",
        },
        "application/problem+json",
      );
    });
    const err = await api.state().catch((e) => e);
    expect(err).toBeInstanceOf(ApiError);
    expect(err.status).toBe(412);
    expect(err.message).toBe("stale version"); // the detail alone: "Precondition failed:" is HTTP's reason phrase
    expect(seen[0].headers.get("Authorization")).toBe("Bearer tok");
    expect(seen[0].url).toBe("http://x/v1/state");
  });

  it("an interaction is multipart with the WAV, the request JSON and an Idempotency-Key", async () => {
    let form: FormData | null = null,
      key = "";
    const api = new Api("http://x", "t", async (request) => {
      form = await request.formData();
      key = request.headers.get("Idempotency-Key") ?? "";
      return reply(200, { outcome: "created" });
    });
    const request = { mode: "add", capture: "hold", dry_run: false, pointer: [{ t: 0, x: 1, y: 0, z: 2 }] } as const;
    await api.interact(new ArrayBuffer(8), { ...request, pointer: [...request.pointer] }, "k1");
    expect(key).toBe("k1");
    expect(JSON.parse(form!.get("request") as string)).toEqual(request);
    const audio = form!.get("audio") as File;
    expect([audio.type, audio.name, audio.size]).toEqual(["audio/wav", "command.wav", 8]);
  });

  it("an unreachable server is an error that says so", async () => {
    const api = new Api("http://nowhere", "t", async () => {
      throw new TypeError("Failed to fetch");
    });
    await expect(api.state()).rejects.toThrow(/cannot be reached/);
  });
});

describe("event stream follower", () => {
  it("resumes after the last event it saw and never delivers one twice", async () => {
    const urls: string[] = [];
    const chunks = [
      ['id: 3\nevent: A\ndata: {"seq":3}\n\n', 'id: 4\nevent: B\ndata: {"seq":4}\n\n'],
      ['id: 4\nevent: B\ndata: {"seq":4}\n\nid: 5\nevent: C\ndata: {"seq":5}\n\n'],
    ];
    const ctrl = new AbortController();
    const got: number[] = [];
    let call = 0;
    const fetcher = (async (url: string) => {
      urls.push(url);
      const parts = chunks[call++];
      if (!parts) {
        ctrl.abort();
        throw new Error("done");
      }
      const body = new ReadableStream({
        start(c) {
          for (const p of parts) c.enqueue(new TextEncoder().encode(p));
          c.close();
        },
      });
      return new Response(body, { status: 200 });
    }) as unknown as typeof fetch;
    await follow(new Api("http://x", "t"), {
      after: 2,
      onEvent: (e) => got.push(e.seq),
      signal: ctrl.signal,
      fetcher,
      retryS: 0.01,
    });
    expect(got).toEqual([3, 4, 5]);
    expect(urls[0]).toContain("after=2");
    expect(urls[1]).toContain("after=4");
  });

  it("stops on a refused token", async () => {
    const statuses: string[] = [];
    const fetcher = (async () => new Response("", { status: 401 })) as unknown as typeof fetch;
    await follow(new Api("", "bad"), {
      after: 0,
      onEvent: () => {},
      onStatus: (_ok, why) => statuses.push(why ?? ""),
      signal: new AbortController().signal,
      fetcher,
    });
    expect(statuses[0]).toMatch(/refused/);
  });
});

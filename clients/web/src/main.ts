import "./style.css";
import { App } from "./app";

// Test builds (vite --mode test) carry Meta's WebXR emulator so that immersive-ar can be tested
// in a desktop browser; the production page never loads it.
async function boot(): Promise<void> {
  if (import.meta.env.MODE === "test" && new URLSearchParams(location.search).has("emulate-xr")) {
    const { installEmulator } = await import("./emulator");
    await installEmulator();
  }
  await new App().start();
}

void boot();

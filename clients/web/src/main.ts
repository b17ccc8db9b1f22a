import "./style.css";
import { App } from "./app";

// Test builds (vite --mode test) carry the hooks the browser tests read (window.mrpos) and Meta's
// WebXR emulator, so that immersive-ar can be tested in a desktop browser; the production page
// loads neither.
async function boot(): Promise<void> {
  const app = new App();
  if (import.meta.env.MODE === "test") {
    const { installHooks } = await import("./test-hooks");
    installHooks(app.store, app.view, () => app.xr);
    if (new URLSearchParams(location.search).has("emulate-xr")) {
      const { installEmulator } = await import("./emulator");
      await installEmulator();
    }
  }
  await app.start();
}

void boot();

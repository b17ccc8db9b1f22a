// What every panel and controller is given: the typed API client, the page's one store, and the
// answer line to tell the person what happened.

import type { Api } from "./api";
import type { Store } from "./store";

export interface Notices {
  say(text: string): void;
  fail(e: Error): void;
}

export interface PanelContext {
  readonly api: Api;
  readonly store: Store;
  readonly notices: Notices;
}

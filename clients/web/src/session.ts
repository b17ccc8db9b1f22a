// Signing in with the token a link or the form gives, and out: the room read first (a refused
// token says why), then the live stream and every panel's first read.

import type { ApiError } from "./api";
import type { PanelContext } from "./context";
import { sessionToken } from "./link";
import { $ } from "./dom";

export const TOKEN_KEY = "mrpos.token";

export interface Started {
  /** After sign-in: the stream followed, the panels read, the menu painted. */
  signedIn(): Promise<void>;
  signedOut(): void;
}

export class Session {
  constructor(
    private ctx: PanelContext,
    private started: Started,
  ) {
    $("signin-form").addEventListener("submit", (e) => {
      e.preventDefault();
      void this.signIn(($("token") as HTMLInputElement).value.trim());
    });
    $("signout").addEventListener("click", () => this.signOut());
  }

  /** The token of the link that opened the page, or of this tab's session; null: the form asks. */
  fromLink(): string | null {
    return sessionToken(TOKEN_KEY);
  }

  showForm(error: string): void {
    $("signin").hidden = false;
    $("panel").hidden = true;
    $("signin-error").textContent = error;
  }

  async signIn(token: string): Promise<void> {
    const { api, store } = this.ctx;
    api.setToken(token);
    try {
      const room = await api.state();
      store.dispatch({ type: "signedIn", room });
      performance.mark("mrpos:ready"); // signed in and the room drawn: what page load is timed to
    } catch (e) {
      sessionStorage.removeItem(TOKEN_KEY);
      const err = e as ApiError;
      this.showForm(
        err.status === 401 || err.status === 403
          ? "That token was refused: it is wrong, revoked or expired. Ask for a new one (mrpos token create --role headset)."
          : err.message,
      );
      return;
    }
    sessionStorage.setItem(TOKEN_KEY, token);
    $("signin").hidden = true;
    $("panel").hidden = false;
    await this.started.signedIn();
  }

  signOut(): void {
    sessionStorage.removeItem(TOKEN_KEY);
    this.ctx.store.dispatch({ type: "signedOut" });
    this.started.signedOut();
    $("study-link").hidden = true; // the next token may not be an experimenter's
    this.showForm("");
  }
}

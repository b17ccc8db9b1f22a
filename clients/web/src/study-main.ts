// The experimenter's page: signs in with an admin token (from the study link's fragment, or pasted)
// and runs the study from there. The participant's headset or phone uses the main page.

import "./style.css";
import { Api, ApiError } from "./api";
import { ExperimenterPage } from "./experimenter";
import { sessionToken } from "./link";
import { $ } from "./dom";

const TOKEN_KEY = "mrpos.study.token"; // not the headset page's: one browser may run both

function answer(text: string, error = false): void {
  const line = Object.assign(document.createElement("p"), { textContent: text });
  if (error) line.className = "error";
  $("answer").replaceChildren(line);
}

async function signIn(api: Api, token: string): Promise<void> {
  api.setToken(token);
  let refused = "";
  try {
    const me = await api.me();
    if (me.role !== "admin")
      refused = `that is a ${me.role} token: the experimenter's page needs an admin token (mrpos token create --role admin)`;
  } catch (e) {
    const err = e as ApiError;
    refused =
      err.status === 401 || err.status === 403
        ? "That token was refused: it is wrong, revoked or expired."
        : err.message;
  }
  if (refused) {
    sessionStorage.removeItem(TOKEN_KEY);
    $("signin").hidden = false;
    $("signin-error").textContent = refused;
    return;
  }
  sessionStorage.setItem(TOKEN_KEY, token);
  $("signin").hidden = true;
  $("study-main").hidden = false;
  await new ExperimenterPage(
    api,
    (t) => answer(t),
    (e) => answer(e.message, true),
  ).open();
  document.body.dataset.ready = "true"; // what the tests wait for
}

async function boot(): Promise<void> {
  const token = sessionToken(TOKEN_KEY);
  const api = new Api("", "");
  $("signin-form").addEventListener("submit", (e) => {
    e.preventDefault();
    void signIn(api, $<HTMLInputElement>("token").value.trim());
  });
  if (token) await signIn(api, token);
  else $("signin").hidden = false;
}

void boot();

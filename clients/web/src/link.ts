// A page's token: from the link that opened it (mrpos demo prints #token=…), kept for the tab's
// session under ``key``; the token leaves the address bar at once.

export function sessionToken(key: string): string | null {
  const fromLink = new URLSearchParams(location.hash.slice(1)).get("token");
  if (fromLink) {
    sessionStorage.setItem(key, fromLink);
    history.replaceState(null, "", location.pathname + location.search);
  }
  return sessionStorage.getItem(key);
}

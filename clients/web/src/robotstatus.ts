// What a person needs to see of a robot besides where it is: localised, Nav2 ready, battery, as
// its daemon last said (GET /v1/robots ▸ condition), in the few words a tag or a row has room for.

import type { Robot } from "./api";

/** Only what is wrong or worth knowing: a healthy, localised robot with a full battery says nothing. */
export function conditionText(r: Robot): string {
  const c = r.condition;
  const parts: string[] = [];
  if (c?.localised === false || (!r.pose && c?.localised !== true))
    parts.push("not localised: give it its initial pose");
  else if (!r.pose) parts.push("no pose report yet"); // localised, its pose reports not back yet (a restart)
  if (c?.navigation_ready === false) parts.push("Nav2 not active");
  if (c?.battery_pct != null) parts.push(`battery ${Math.round(c.battery_pct)} %${c.charging ? ", charging" : ""}`);
  else if (c?.charging) parts.push("charging");
  if (c?.docked) parts.push("docked");
  return parts.join(" · ");
}

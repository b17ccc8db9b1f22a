// The paper's hand menu: Beacon opens it; Add, Edit (take, then place), Go and Delete are modes;
// Back closes the menu, Off leaves the mode. One command at a time: while one is in flight the
// menu is busy and nothing else is sent. Place (by hand, no speech) is the study's manual
// condition; in a trial the menu offers only what its condition allows.

import type { Schemas } from "./api";

export type Mode = "off" | "menu" | "add" | "take" | "place" | "go" | "delete" | "hand";
export type Button = "Beacon" | "Back" | "Off" | "Add" | "Edit" | "Go" | "Delete" | "Place";
/** The condition of the trial running on this headset, if one runs. */
export type Condition = "mrpos" | "manual" | null;

const SPOKEN: Button[] = ["Add", "Edit", "Go", "Delete"];
/** What a spoken command asks for: the server's type. */
export type ApiMode = Schemas["Mode"];

export interface Answer {
  outcome: string;
  beacons: { id: string }[];
}

export class Menu {
  mode: Mode = "off";
  busy = false;
  taken: string | null = null; // the beacon Edit's take selected
  condition: Condition = null;

  /** Which buttons the current state offers. */
  get buttons(): Button[] {
    if (this.mode === "off") return ["Beacon"];
    if (this.mode !== "menu") return ["Back", "Off"];
    if (this.condition === "manual") return ["Back", "Off", "Place"];
    return ["Back", "Off", ...SPOKEN, ...(this.condition === "mrpos" ? [] : ["Place" as const])];
  }

  /** A trial started or ended: a mode its condition does not allow is left. */
  setCondition(c: Condition): void {
    this.condition = c;
    const spoken = ["add", "take", "place", "go", "delete"].includes(this.mode);
    if ((c === "manual" && spoken) || (c === "mrpos" && this.mode === "hand")) {
      this.mode = "menu";
      this.taken = null;
    }
  }

  press(b: Button): void {
    if (this.busy) return;
    switch (b) {
      case "Beacon":
        this.mode = "menu";
        break;
      case "Back":
        this.mode = this.mode === "menu" ? "off" : "menu";
        this.taken = null;
        break;
      case "Off":
        this.mode = "off";
        this.taken = null;
        break;
      case "Add":
        this.mode = "add";
        break;
      case "Edit":
        this.mode = "take";
        this.taken = null;
        break;
      case "Go":
        this.mode = "go";
        break;
      case "Delete":
        this.mode = "delete";
        break;
      case "Place":
        this.mode = "hand";
        break;
    }
  }

  /** Whether speech is listened to now. */
  get listening(): boolean {
    return !this.busy && ["add", "take", "place", "go", "delete"].includes(this.mode);
  }

  /** What a spoken command in this state asks of the server. */
  request(): { mode: ApiMode; beacon_id?: string } | null {
    switch (this.mode) {
      case "add":
        return { mode: "add" };
      case "take":
        return { mode: "take" };
      case "place":
        return this.taken ? { mode: "edit", beacon_id: this.taken } : null;
      case "go":
        return { mode: "go" };
      case "delete":
        return { mode: "delete" };
      default:
        return null;
    }
  }

  sent(): void {
    this.busy = true;
  }

  /** The server's answer (or null when the command failed): take selects, edit places once. */
  answered(a: Answer | null): void {
    this.busy = false;
    if (!a) return;
    if (this.mode === "take" && a.outcome === "selected" && a.beacons[0]) {
      this.taken = a.beacons[0].id;
      this.mode = "place";
    } else if (this.mode === "place" && a.outcome === "moved") {
      this.taken = null;
      this.mode = "take";
    }
  }

  get label(): string {
    const names: Record<Mode, string> = {
      off: "Off — press Beacon (B) to place, edit, send or delete beacons",
      menu:
        this.condition === "manual"
          ? "Beacon menu: Place (P)"
          : `Beacon menu: Add (A), Edit (E), Go (G), Delete (D)${this.condition ? "" : ", Place (P)"}`,
      add: "Add: point and say the place",
      take: "Edit: point at a beacon and say “take”",
      place: "Edit: point at the new spot and say the place",
      go: "Go: point at a beacon and say “go”",
      delete: "Delete: point at a beacon and say “delete”",
      hand: "Place: press where it stands, drag toward where it faces (the camera holds still)",
    };
    return names[this.mode] + (this.busy ? " (working…)" : "");
  }
}

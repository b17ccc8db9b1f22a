// Test builds only: an emulated Meta Quest 3 (IWER) in a synthetic room (@iwer/sem), so the
// page's WebXR path runs in Chromium. Tests drive it through window.mrposXr.

import { XRDevice, metaQuest3 } from "iwer";
import { SyntheticEnvironmentModule } from "@iwer/sem";
// A 12 m x 12 m empty floor: the traces reach 3 m from the marker, and furniture would catch the ray.
import room from "./emulator-room.json";

export async function installEmulator(): Promise<void> {
  const device = new XRDevice(metaQuest3);
  device.installRuntime({ forceInstall: true });
  device.installSEM(SyntheticEnvironmentModule);
  device.sem?.loadEnvironment(room);
  (window as unknown as { mrposXr: XRDevice }).mrposXr = device;
}

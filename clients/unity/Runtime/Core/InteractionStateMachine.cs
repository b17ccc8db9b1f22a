// The hand menu's modes and which request each spoken command sends in each of them.
namespace MRPoS.Core
{
    public enum MenuButton { Back, Off, Add, Edit, Go, Delete }

    /// <summary>Place: the manual condition's air-tap placement, the only mode while a manual trial runs.</summary>
    public enum Mode { Off, Add, EditTake, EditPlace, Go, Delete, Place }

    public sealed class InteractionStateMachine
    {
        public Mode Mode { get; private set; }
        /// <summary>The beacon Take selected, which the next Edit command moves.</summary>
        public string TakenBeaconId { get; private set; }

        /// <summary>A command is in flight: no second one is sent, and the menu waits for the answer.</summary>
        public bool Busy { get; private set; }

        /// <summary>Listen for commands only in a mode that uses them, and one at a time: "Off" must never act on talk.</summary>
        public bool Listening { get { return Mode != Mode.Off && Mode != Mode.Place && !Busy; } }

        /// <summary>A manual trial runs (StudyCondition.SpokenCommandsOn is false): placement by hand only.</summary>
        public bool Manual { get; private set; }

        /// <summary>The trial's condition changed: a manual trial puts the menu in Place; its end, in Off.</summary>
        public void SetManual(bool manual)
        {
            if (manual == Manual) return;
            Manual = manual;
            Mode = manual ? Mode.Place : Mode.Off;
            TakenBeaconId = null;
        }

        public void Press(MenuButton button)
        {
            if (Busy) return;  // the answer to the command in flight belongs to the mode it was said in
            if (Manual)
            {
                // the spoken modes are not this trial's method: Off pauses, anything else is placing by hand
                Mode = button == MenuButton.Off ? Mode.Off : Mode.Place;
                return;
            }
            switch (button)
            {
                case MenuButton.Back:
                    Mode = Mode == Mode.EditPlace ? Mode.EditTake : Mode.Off;
                    if (Mode != Mode.EditPlace) TakenBeaconId = null;
                    break;
                case MenuButton.Off: Mode = Mode.Off; TakenBeaconId = null; break;
                case MenuButton.Add: Mode = Mode.Add; TakenBeaconId = null; break;
                case MenuButton.Edit: Mode = Mode.EditTake; TakenBeaconId = null; break;
                case MenuButton.Go: Mode = Mode.Go; TakenBeaconId = null; break;
                case MenuButton.Delete: Mode = Mode.Delete; TakenBeaconId = null; break;
            }
        }

        /// <summary>
        /// The request for a finished voice command, or null when this mode sends none.
        /// <paramref name="raycastBeaconId"/> is the beacon the pointer hits now, if any.
        /// </summary>
        public InteractionRequest RequestFor(System.Collections.Generic.List<PointerSample> pointer, string raycastBeaconId)
        {
            if (Busy) return null;
            string mode;
            string beacon = raycastBeaconId;
            switch (Mode)
            {
                case Mode.Add: mode = "add"; beacon = null; break;
                case Mode.EditTake: mode = "take"; break;
                case Mode.EditPlace: mode = "edit"; beacon = TakenBeaconId; break;
                case Mode.Go: mode = "go"; break;
                case Mode.Delete: mode = "delete"; break;
                default: return null;
            }
            return new InteractionRequest { Mode = mode, Pointer = pointer, BeaconId = beacon };
        }

        /// <summary>The request from RequestFor went out: busy until OnResult or OnFailed.</summary>
        public void Sent() { Busy = true; }

        /// <summary>The command failed (no answer, or a problem): the menu is free again, in the same mode.</summary>
        public void OnFailed() { Busy = false; }

        /// <summary>Move on after the server's answer: Take leads to placing, a placed beacon to the next Take.</summary>
        public void OnResult(InteractionResult result)
        {
            Busy = false;
            if (Mode == Mode.EditTake && result.Outcome == "selected" && result.Beacons.Count == 1)
            {
                TakenBeaconId = result.Beacons[0].Id;
                Mode = Mode.EditPlace;
            }
            else if (Mode == Mode.EditPlace && result.Outcome == "moved")
            {
                TakenBeaconId = null;
                Mode = Mode.EditTake;
            }
        }
    }
}

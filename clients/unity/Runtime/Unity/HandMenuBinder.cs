using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Wire the MRTK3 hand menu's buttons (PressableButton's OnClicked) to these methods in the inspector:
    /// Beacon ▸ Back, Off, Add, Edit, Go, Delete; Undo; Calibration.
    /// </summary>
    public class HandMenuBinder : MonoBehaviour
    {
        public MrposController controller;
        public MicrophoneCapture microphone;

        void Press(MenuButton b)
        {
            controller.Machine.Press(b);  // ignored while a command is in flight
            controller.Show(controller.Machine.Busy ? "wait for the answer" : "mode: " + controller.Machine.Mode);
        }

        public void OnBack() { Press(MenuButton.Back); }
        public void OnOff() { Press(MenuButton.Off); }
        public void OnAdd() { Press(MenuButton.Add); }
        public void OnEdit() { Press(MenuButton.Edit); }
        public void OnGo() { Press(MenuButton.Go); }
        public void OnDelete() { Press(MenuButton.Delete); }
        public void OnUndo() { controller.Undo(); }
        public void OnCalibration() { microphone.Calibrate(); }
    }
}

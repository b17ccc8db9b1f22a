using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Wire the MRTK3 hand menu's buttons (PressableButton.OnClicked) to these methods in the inspector:
    /// Beacon ▸ Back, Off, Add, Edit, Go, Delete, and Calibration.
    /// </summary>
    public class HandMenuBinder : MonoBehaviour
    {
        public MrposController controller;
        public MicrophoneCapture microphone;

        public void OnBack() { controller.Machine.Press(MenuButton.Back); }
        public void OnOff() { controller.Machine.Press(MenuButton.Off); }
        public void OnAdd() { controller.Machine.Press(MenuButton.Add); }
        public void OnEdit() { controller.Machine.Press(MenuButton.Edit); }
        public void OnGo() { controller.Machine.Press(MenuButton.Go); }
        public void OnDelete() { controller.Machine.Press(MenuButton.Delete); }
        public void OnCalibration() { microphone.Calibrate(); }
    }
}

using System;
using System.Collections.Generic;
using MixedReality.Toolkit;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// The paper's hand menu on MRTK3's HandMenuBase: its own button is the template for one button per
    /// action (Talk, Back, Off, Add, Edit, Go, Delete, Undo, Stage, Calibration), labelled and wired here, so the
    /// sample scene needs no references into the prefab. Talk is held, not clicked: pinch it and speak, let
    /// go when done; the command is then sent as addressed to the system (capture "hold"), which the
    /// server trusts further than a sentence voice activity alone caught. The methods are public so that a
    /// menu of your own can wire its buttons to them in the inspector instead (Talk: select entered/exited).
    /// </summary>
    public class HandMenuBinder : MonoBehaviour
    {
        public MrposController controller;
        public MicrophoneCapture microphone;
        [Tooltip("An MRTK3 hand menu (e.g. HandMenuBase); empty: wire OnBack ... OnCalibration yourself")]
        public GameObject handMenu;
        [Tooltip("Columns of the menu's grid: HandMenuBase's is one column of 32 mm cells, and nine buttons would make it about 29 cm tall")]
        public int columns = 3;

        void Start()
        {
            if (handMenu == null) return;
            var existing = handMenu.GetComponentsInChildren<StatefulInteractable>(true);
            if (existing.Length == 0)
            {
                Debug.LogWarning("HandMenuBinder: " + handMenu.name + " has no MRTK3 button to copy");
                return;
            }
            var template = existing[0];
            var talk = Instantiate(template, template.transform.parent);
            talk.name = "Talk";
            Caption(talk.gameObject, "Talk");
            // XRI's select: pinch (or a poke) down is entered, its release exited; a hand tracked away exits too
            talk.firstSelectEntered.AddListener(_ => OnTalkPressed());
            talk.lastSelectExited.AddListener(_ => OnTalkReleased());
            foreach (var action in Actions())
            {
                var button = Instantiate(template, template.transform.parent);
                button.name = action.Key;
                Caption(button.gameObject, action.Key);
                var act = action.Value;
                button.OnClicked.AddListener(() => act());
            }
            foreach (var b in existing) b.gameObject.SetActive(false);  // the prefab's placeholders
            Lay(template.transform.parent);
        }

        // HandMenuBase's Buttons-GridLayout: a GridLayoutGroup of one fixed column, sized by a ContentSizeFitter,
        // so more columns make the backplate wider and shorter by themselves. The cells keep the prefab's
        // size: the Action Button's own visuals are made for it.
        void Lay(Transform content)
        {
            var grid = content.GetComponent<UnityEngine.UI.GridLayoutGroup>();
            if (grid == null) return;  // a menu of another layout: its own
            grid.constraint = UnityEngine.UI.GridLayoutGroup.Constraint.FixedColumnCount;
            grid.constraintCount = Mathf.Max(1, columns);
        }

        IEnumerable<KeyValuePair<string, Action>> Actions()
        {
            yield return new KeyValuePair<string, Action>("Back", OnBack);
            yield return new KeyValuePair<string, Action>("Off", OnOff);
            yield return new KeyValuePair<string, Action>("Add", OnAdd);
            yield return new KeyValuePair<string, Action>("Edit", OnEdit);
            yield return new KeyValuePair<string, Action>("Go", OnGo);
            yield return new KeyValuePair<string, Action>("Delete", OnDelete);
            yield return new KeyValuePair<string, Action>("Undo", OnUndo);
            yield return new KeyValuePair<string, Action>("Stage", OnStage);
            yield return new KeyValuePair<string, Action>("Calibration", OnCalibration);
        }

        // MRTK3's action button shows a font icon and keeps its text child hidden: show the word instead.
        static void Caption(GameObject button, string word)
        {
            foreach (var text in button.GetComponentsInChildren<TMPro.TMP_Text>(true))
            {
                bool isLabel = text.gameObject.name == "Text";
                text.gameObject.SetActive(isLabel);
                if (!isLabel) continue;
                text.text = word;
                // a word longer than the cell shrinks to fit instead of running over the button's edge
                text.enableAutoSizing = true;
                text.fontSizeMax = text.fontSize;
                text.fontSizeMin = text.fontSize * 0.4f;
                text.enableWordWrapping = false;
            }
        }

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
        public void OnStage() { controller.Stage(); }
        public void OnCalibration() { microphone.Calibrate(); }
        public void OnTalkPressed() { microphone.HoldTalk(); }
        public void OnTalkReleased() { microphone.ReleaseTalk(); }
    }
}

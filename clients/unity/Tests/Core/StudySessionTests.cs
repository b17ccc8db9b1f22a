using System.Collections.Generic;
using MRPoS.Core;
using NUnit.Framework;

namespace MRPoS.Core.Tests
{
    /// <summary>The headset's side of a study: the condition, MRNaB's air-tap placement, the experimenter's steps.</summary>
    [TestFixture]
    public class StudySessionTests
    {
        static Trial Running(string condition) { return new Trial { Condition = condition, Running = true }; }

        [Test]
        public void AManualTrialTurnsSpokenCommandsOffAndItsEndTurnsThemBack()
        {
            Assert.IsTrue(StudyCondition.SpokenCommandsOn(null));
            Assert.IsTrue(StudyCondition.SpokenCommandsOn(Running("mrpos")));
            Assert.IsFalse(StudyCondition.SpokenCommandsOn(Running("manual")));
            Assert.IsTrue(StudyCondition.SpokenCommandsOn(new Trial { Condition = "manual", Running = false }));

            var menu = new InteractionStateMachine();
            menu.Press(MenuButton.Add);
            menu.SetManual(true);
            Assert.AreEqual(Mode.Place, menu.Mode);
            Assert.IsFalse(menu.Listening, "nothing is listened for in a manual trial");
            Assert.IsNull(menu.RequestFor(new List<PointerSample>(), null));
            menu.Press(MenuButton.Go);
            Assert.AreEqual(Mode.Place, menu.Mode, "the spoken modes are not offered");
            menu.Press(MenuButton.Off);
            Assert.AreEqual(Mode.Off, menu.Mode);
            menu.Press(MenuButton.Add);
            Assert.AreEqual(Mode.Place, menu.Mode);
            menu.SetManual(false);
            Assert.AreEqual(Mode.Off, menu.Mode);
            menu.Press(MenuButton.Add);
            Assert.IsTrue(menu.Listening);
        }

        [Test]
        public void TapDragReleasePlacesFacingTheDragAndTimesTheGesture()
        {
            var hand = new HandPlacement();
            Assert.AreEqual(Gesture.None, hand.Tick(0.0, false, new Vec3(1, 0, 1), null));
            Assert.AreEqual(Gesture.Pressed, hand.Tick(10.0, true, new Vec3(1, 0.02, 1), null));
            Assert.AreEqual(Gesture.None, hand.Tick(10.5, true, new Vec3(1.5, 0, 1), null));
            var preview = hand.Preview(new Vec3(2, 0, 1));
            Assert.That(preview.Rotation.UnityYaw(), Is.EqualTo(90).Within(1e-9), "toward +x");
            Assert.AreEqual(Gesture.Placed, hand.Tick(11.25, false, new Vec3(1, 0, 2), null));
            var placed = hand.Last;
            Assert.AreEqual(1.0, placed.Position.X);
            Assert.AreEqual(0.0, placed.Position.Y, "on the floor");
            Assert.That(placed.Rotation.UnityYaw(), Is.EqualTo(0).Within(1e-9), "toward +z, where the ray was let go");
            Assert.AreEqual(1.25, placed.Seconds, 1e-9);
            Assert.IsNull(placed.BeaconId);
            Assert.IsNull(hand.Pending);
        }

        [Test]
        public void AReleaseOnTheSpotWaitsForATapThatSetsTheHeading()
        {
            var hand = new HandPlacement();
            hand.Tick(0, true, new Vec3(0, 0, 0), null);
            Assert.AreEqual(Gesture.AwaitingHeading, hand.Tick(0.4, false, new Vec3(0.05, 0, 0.05), null));
            Assert.IsTrue(hand.Pending.HasValue);
            Assert.AreEqual(Gesture.Placed, hand.Tick(2.0, true, new Vec3(-1, 0, 0), null));
            Assert.That(hand.Last.Rotation.UnityYaw(), Is.EqualTo(-90).Within(1e-9));
            Assert.AreEqual(2.0, hand.Last.Seconds, 1e-9);
            Assert.AreEqual(Gesture.None, hand.Tick(2.2, false, new Vec3(-1, 0, 0), null), "that tap's release places nothing more");
        }

        [Test]
        public void ATapOnABeaconTakesItAndTheNextPlacementMovesIt()
        {
            var hand = new HandPlacement();
            Assert.AreEqual(Gesture.Taken, hand.Tick(0, true, new Vec3(0, 0, 0), "b-7"));
            Assert.AreEqual("b-7", hand.Taken);
            Assert.AreEqual(Gesture.None, hand.Tick(0.2, false, new Vec3(0, 0, 0), "b-7"));
            hand.Tick(1.0, true, new Vec3(2, 0, 2), null);
            Assert.AreEqual(Gesture.Placed, hand.Tick(1.8, false, new Vec3(2, 0, 3), null));
            Assert.AreEqual("b-7", hand.Last.BeaconId);
            Assert.IsNull(hand.Taken, "one move per take");
            Assert.AreEqual(Gesture.None, hand.Tick(2, true, null, null), "a pinch pointing nowhere does nothing");
        }

        [Test]
        public void TheCalibrationShowsEachPromptAndWhatWasHeard()
        {
            var round = new CalibrationRound(new List<string> { "Make an object here facing Chair", "Make an object here facing Tv" });
            StringAssert.Contains("\u201cMake an object here facing Chair\u201d (1 of 2)", round.Describe());
            round.Heard("   ");
            StringAssert.Contains("nothing was heard", round.Describe());
            Assert.AreEqual(0, round.Index);
            round.Heard("Make an object here facing chair.");
            StringAssert.Contains("heard \u201cMake an object here facing chair.\u201d", round.Describe());
            StringAssert.Contains("(2 of 2)", round.Describe());
            round.Heard("make an object here facing TV");
            Assert.IsTrue(round.Finished);
            StringAssert.Contains("done", round.Describe());
        }

        [Test]
        public void TheExperimentersStepsReadFromTheWire()
        {
            var json = "{\"prompt\":{\"study_id\":\"s\",\"token_name\":\"hololens-1\",\"participant\":\"P01\",\"step\":\"instructions\"," +
                       "\"condition\":\"manual\",\"stage\":\"Stage 1\",\"seq\":42,\"at\":\"2026-12-24T10:00:00Z\",\"done\":false}," +
                       "\"study_name\":\"paper\",\"conditions\":[\"mrpos\",\"manual\"],\"instruction\":\"Place the beacons by hand.\"," +
                       "\"calibration\":[],\"tlx\":null}";
            var shown = Json.Read<ShownPrompt>(json);
            Assert.AreEqual(42, shown.Prompt.Seq);
            var line = PromptPanel.Describe(shown);
            StringAssert.Contains("Stage 1: manual", line);
            StringAssert.Contains("Place the beacons by hand.", line);
            shown.Prompt.Step = "sus";
            StringAssert.Contains("on your phone", PromptPanel.Describe(shown));
            shown.Prompt.Done = true;
            Assert.IsNull(PromptPanel.Describe(shown));
            Assert.IsNull(PromptPanel.Describe(null));
            StringAssert.Contains("\"placed_in_s\":1.5", Json.Write(new BeaconPlace { Position = new Vec3(0, 0, 1), Rotation = Quat.Identity, PlacedInS = 1.5 }));
            StringAssert.DoesNotContain("placed_in_s", Json.Write(new BeaconPlace { Position = new Vec3(0, 0, 1), Rotation = Quat.Identity }));
        }
    }
}

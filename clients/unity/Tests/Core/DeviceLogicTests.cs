using System;
using System.Linq;
using MRPoS.Core;
using NUnit.Framework;

namespace MRPoS.Core.Tests
{
    [TestFixture]
    public class ResamplingTests
    {
        static float[] Sine(double hz, int rate, double seconds, double amplitude = 0.5)
        {
            return Enumerable.Range(0, (int)(rate * seconds)).Select(i => (float)(amplitude * Math.Sin(2 * Math.PI * hz * i / rate))).ToArray();
        }

        static double Rms(float[] x, int skip)
        {
            var mid = x.Skip(skip).Take(x.Length - 2 * skip).ToArray();
            return Math.Sqrt(mid.Select(v => (double)v * v).Average());
        }

        [Test]
        public void SpeechBandPassesAt48kTo16k()
        {
            var out16 = Wav.Resample(Sine(1000, 48000, 0.5), 48000, 16000);
            Assert.AreEqual(8000, out16.Length);
            Assert.That(Rms(out16, 200), Is.EqualTo(0.5 / Math.Sqrt(2)).Within(0.01));
        }

        [Test]
        public void WhatIsAboveTheNewNyquistDoesNotFoldBackIntoSpeech()
        {
            // 12 kHz at 48 kHz: linear interpolation to 16 kHz writes it as a 4 kHz tone of about the same size
            var out16 = Wav.Resample(Sine(12000, 48000, 0.5), 48000, 16000);
            Assert.That(Rms(out16, 200), Is.LessThan(0.02 * 0.5));
        }

        [Test]
        public void AConstantStaysConstantToTheEnds()
        {
            var out16 = Wav.Resample(Enumerable.Repeat(0.25f, 4410).ToArray(), 44100, 16000);
            Assert.That(out16.Min(), Is.EqualTo(0.25f).Within(1e-4));
            Assert.That(out16.Max(), Is.EqualTo(0.25f).Within(1e-4));
        }

        [Test]
        public void ThreeToOneDecimationIsTheResamplersFilterPrecomputed()
        {
            var d = Decimator.For(3);
            Assert.AreSame(d, Decimator.For(3));  // made once, kept
            Assert.AreEqual(2 * 50 + 1, d.KernelLength);  // 16 zero crossings at 0.95/3 of the input's Nyquist
            var voice = Sine(1000, 48000, 0.5).Zip(Sine(2700, 48000, 0.5, 0.2), (a, b) => a + b).ToArray();
            var fast = d.Apply(voice);
            var general = Wav.Resample(voice, 48000, 16000);
            Assert.AreEqual(general.Length, fast.Length);
            for (int i = 0; i < fast.Length; i++) Assert.That(fast[i], Is.EqualTo(general[i]).Within(2e-3), "sample " + i);
        }

        [Test]
        public void DecimationPassesSpeechStopsWhatWouldFoldAndKeepsConstants()
        {
            var d = Decimator.For(3);
            Assert.That(Rms(d.Apply(Sine(1000, 48000, 0.5)), 200), Is.EqualTo(0.5 / Math.Sqrt(2)).Within(0.01));
            Assert.That(Rms(d.Apply(Sine(12000, 48000, 0.5)), 200), Is.LessThan(0.02 * 0.5));
            var flat = d.Apply(Enumerable.Repeat(0.25f, 4800).ToArray());
            Assert.AreEqual(1600, flat.Length);
            Assert.That(flat.Min(), Is.EqualTo(0.25f).Within(1e-5));
            Assert.That(flat.Max(), Is.EqualTo(0.25f).Within(1e-5));
        }

        [Test]
        public void A48kCommandIsEncodedThroughTheDecimator()
        {
            var x = Sine(440, 48000, 0.25);
            int rate;
            var back = Wav.Decode(Wav.Encode(x, 48000), out rate);
            var want = Decimator.For(3).Apply(x);
            Assert.AreEqual(want.Length, back.Length);
            for (int i = 0; i < back.Length; i++) Assert.That(back[i], Is.EqualTo(want[i]).Within(1.0 / 32767 + 1e-6));
        }

        [Test]
        public void ChannelsAreMixedNotDropped()
        {
            // the voice is on the second channel only: keeping the first would keep silence
            var stereo = new float[] { 0f, 0.8f, 0f, -0.4f, 0f, 0.2f };
            CollectionAssert.AreEqual(new[] { 0.4f, -0.2f, 0.1f }, Channels.ToMono(stereo, 2));
            Assert.AreSame(stereo, Channels.ToMono(stereo, 1));
        }
    }

    [TestFixture]
    public class EventFollowTests
    {
        [Test]
        public void TheStreamIsFollowedFromTheHeadAndResumesAfterTheLastEventSeen()
        {
            var cursor = new EventCursor();
            Assert.IsFalse(cursor.Started);
            cursor.StartAt(41);  // the room as read includes events up to 41
            Assert.AreEqual(41, cursor.After);
            Assert.IsFalse(cursor.Saw("40"), "history already read is no change");
            Assert.IsFalse(cursor.Saw("41"));
            Assert.IsTrue(cursor.Saw("42"));
            Assert.IsTrue(cursor.Saw("44"));
            Assert.IsFalse(cursor.Saw("43"), "a replay after a reconnect");
            Assert.IsFalse(cursor.Saw(null));
            Assert.IsFalse(cursor.Saw("not a seq"));
            Assert.AreEqual(44, cursor.After);  // what a reconnect asks for
        }

        [Test]
        public void ABurstOfChangesCostsTwoReloadsNotOneEach()
        {
            var reloads = new ReloadCoalescer();
            int started = 0;
            if (reloads.Request()) started++;
            for (int i = 0; i < 49; i++) if (reloads.Request()) started++;
            Assert.AreEqual(1, started);
            Assert.IsTrue(reloads.Finished(), "changes came while it ran: once more");
            Assert.IsFalse(reloads.Finished());
            Assert.IsTrue(reloads.Request(), "idle again: the next change reloads at once");
            Assert.IsFalse(reloads.Finished());
        }
    }

    [TestFixture]
    public class TrackingGateTests
    {
        [Test]
        public void ABuildWithoutATrackerIsRefusedOnADeviceUnlessItsRigSaysTheMarkerIsFixed()
        {
            Assert.AreEqual(TargetTracking.Tracked, TrackerlessPolicy.Status(true, false), "play mode: no marker at all");
            Assert.AreEqual(TargetTracking.NoTracker, TrackerlessPolicy.Status(false, false));
            Assert.AreEqual(TargetTracking.Tracked, TrackerlessPolicy.Status(false, true));
            var gate = new TrackingGate();
            gate.Update(TrackerlessPolicy.Status(false, false));
            Assert.IsFalse(gate.Ready);
            StringAssert.Contains("no image tracker", gate.Reason);
            StringAssert.Contains("Vuforia", gate.Reason);
        }

        [Test]
        public void NothingIsSentBeforeTheMarkerIsSeen()
        {
            var gate = new TrackingGate();
            Assert.IsFalse(gate.Ready);
            StringAssert.Contains("has not been seen", gate.Reason);
            gate.Update(TargetTracking.ExtendedTracked);  // extended before any detection is the start frame
            Assert.IsFalse(gate.Ready);
            gate.Update(TargetTracking.Tracked);
            Assert.IsTrue(gate.Ready);
            Assert.IsNull(gate.Reason);
        }

        [Test]
        public void ExtendedTrackingHoldsButLimitedOrLostDoesNot()
        {
            var gate = new TrackingGate();
            gate.Update(TargetTracking.Tracked);
            gate.Update(TargetTracking.ExtendedTracked);
            Assert.IsTrue(gate.Ready);
            gate.Update(TargetTracking.Limited);
            Assert.IsFalse(gate.Ready);
            StringAssert.Contains("uncertain (Limited)", gate.Reason);
            gate.Update(TargetTracking.Lost);
            Assert.IsFalse(gate.Ready);
            gate.Update(TargetTracking.Tracked);
            Assert.IsTrue(gate.Ready);
        }

        [Test]
        public void AMarkerAtAnotherScaleIsRefused()
        {
            var gate = new TrackingGate(printedWidthM: 0.20);
            gate.Update(TargetTracking.Tracked, 1, 0.203);
            Assert.IsTrue(gate.Ready, "within 5 %");
            gate.Update(TargetTracking.Tracked, 1, 0.25);
            Assert.IsFalse(gate.Ready);
            StringAssert.Contains("takes the marker to be 25.0 cm wide, but it is printed 20.0 cm", gate.Reason);
            gate.Update(TargetTracking.Tracked, 0.2, 0.20);  // the anchor on an image target scaled by its width
            Assert.IsFalse(gate.Ready);
            StringAssert.Contains("scaled 0.2x", gate.Reason);
            gate.Update(TargetTracking.Tracked, 1, 0.20);
            Assert.IsTrue(gate.Ready);
            var unconfigured = new TrackingGate();
            unconfigured.Update(TargetTracking.Tracked, 1, 0.5);
            Assert.IsTrue(unconfigured.Ready, "no printed width configured: the width is not checked");
        }
    }
}

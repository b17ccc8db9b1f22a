// The floor point under the pointer, every 0.1 s while the voice is active (the paper's Input Acquirer).
using System.Collections.Generic;

namespace MRPoS.Core
{
    public sealed class PointerSampler
    {
        public double IntervalSeconds = 0.1;
        readonly List<PointerSample> _samples = new List<PointerSample>();
        readonly List<string> _beacons = new List<string>();  // the beacon under the ray at each sample
        double _onset, _next;
        bool _active;

        public bool Active { get { return _active; } }

        public void Start(double now)
        {
            _samples.Clear();
            _beacons.Clear();
            _onset = now;
            _next = now;
            _active = true;
        }

        /// <summary>
        /// Call every frame with the pointer's floor hit in the target frame (null: no hit) and the beacon
        /// the ray is on (null: none).
        /// </summary>
        public void Tick(double now, Vec3? floorHit, string beaconUnderRay = null)
        {
            if (!_active || now < _next) return;
            // Catch up in whole intervals so a slow frame does not shift every later sample.
            while (_next <= now) _next += IntervalSeconds;
            if (floorHit.HasValue)
            {
                _samples.Add(new PointerSample(now - _onset, floorHit.Value));
                _beacons.Add(beaconUnderRay);
            }
        }

        /// <summary>
        /// The samples taken while the user spoke: those after <paramref name="voicedSeconds"/> (the closing
        /// silence the VAD waits through before it calls the command over) are dropped.
        /// </summary>
        public List<PointerSample> Stop(double voicedSeconds = double.MaxValue)
        {
            _active = false;
            int keep = 0;
            while (keep < _samples.Count && _samples[keep].T <= voicedSeconds + 1e-9) keep++;
            BeaconAtEnd = null;
            for (int i = keep - 1; i >= 0 && BeaconAtEnd == null; i--) BeaconAtEnd = _beacons[i];
            return _samples.GetRange(0, keep);
        }

        /// <summary>After Stop: the beacon the ray was on when the voice ended (Take, Go and Delete act on it).</summary>
        public string BeaconAtEnd { get; private set; }
    }
}

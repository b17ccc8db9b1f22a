// The floor point under the pointer, every 0.1 s while the voice is active (the paper's Input Acquirer).
using System.Collections.Generic;

namespace MRPoS.Core
{
    public sealed class PointerSampler
    {
        public double IntervalSeconds = 0.1;
        readonly List<PointerSample> _samples = new List<PointerSample>();
        double _onset, _next;
        bool _active;

        public void Start(double now)
        {
            _samples.Clear();
            _onset = now;
            _next = now;
            _active = true;
        }

        /// <summary>Call every frame with the pointer's floor hit in the target frame (null: no hit).</summary>
        public void Tick(double now, Vec3? floorHit)
        {
            if (!_active || now < _next) return;
            // Catch up in whole intervals so a slow frame does not shift every later sample.
            while (_next <= now) _next += IntervalSeconds;
            if (floorHit.HasValue) _samples.Add(new PointerSample(now - _onset, floorHit.Value));
        }

        public List<PointerSample> Stop()
        {
            _active = false;
            return new List<PointerSample>(_samples);
        }
    }
}

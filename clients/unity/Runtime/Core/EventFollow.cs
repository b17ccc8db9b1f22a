// Following the event stream from where the room was read, and reloading what changed without
// reloading once per event.
using System;

namespace MRPoS.Core
{
    /// <summary>
    /// Where the event stream is followed from: the log's head when the room was read (its history is
    /// in what was read), then every event's id as it comes, so that a reconnect resumes after the last
    /// event seen and replays nothing.
    /// </summary>
    public sealed class EventCursor
    {
        public long After { get; private set; }
        public bool Started { get; private set; }

        /// <summary>The room was read as of <paramref name="head"/>: follow from there.</summary>
        public void StartAt(long head)
        {
            After = Math.Max(0, head);
            Started = true;
        }

        /// <summary>An event arrived; its SSE id is its seq. Returns false for one already seen (a replay).</summary>
        public bool Saw(string id)
        {
            long seq;
            if (!long.TryParse(id, out seq) || seq <= After) return false;
            After = seq;
            return true;
        }
    }

    /// <summary>
    /// At most one reload in flight, and at most one more after it however many events came in
    /// between: a burst of fifty changes costs two reloads, not fifty.
    /// </summary>
    public sealed class ReloadCoalescer
    {
        bool _running, _again;

        /// <summary>Something changed. True: start a reload now; false: one is running and will be followed by another.</summary>
        public bool Request()
        {
            if (_running) { _again = true; return false; }
            _running = true;
            return true;
        }

        /// <summary>The reload finished. True: run one more (changes came while it ran).</summary>
        public bool Finished()
        {
            if (_again) { _again = false; return true; }
            _running = false;
            return false;
        }
    }
}

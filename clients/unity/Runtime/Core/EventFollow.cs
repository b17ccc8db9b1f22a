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
        /// <summary>The server's event log the cursor is of (null: a server that does not name it).</summary>
        public string Log { get; private set; }

        /// <summary>The room was read as of <paramref name="head"/> of <paramref name="log"/>: follow from there.</summary>
        public void StartAt(long head, string log = null)
        {
            After = Math.Max(0, head);
            Log = log;
            Started = true;
        }

        /// <summary>
        /// Whether the server's log (<paramref name="log"/>, last event <paramref name="head"/>) is another than
        /// this cursor's: a database made anew starts its seqs at 1 again, and every event would look already
        /// seen. Then read the room again (<see cref="Forget"/>) instead of following.
        /// </summary>
        public bool OfAnotherLog(string log, long head)
        {
            if (!Started) return true;
            if (Log == null || log == null) return After > head;  // unnamed: only a cursor past the end tells
            return Log != log;
        }

        public void Forget()
        {
            Started = false;
            After = 0;
            Log = null;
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

    /// <summary>
    /// The event stream's keep-alive, watched: the server sends a ping every few seconds (15 by default),
    /// so a stream that has said nothing for two of them and a margin is dead, even when no error says so
    /// (a Wi-Fi that dropped silently). Then it is dropped and followed again.
    /// </summary>
    public sealed class StreamWatchdog
    {
        public readonly double SilentAfterS;
        double _last = double.NaN;

        public StreamWatchdog(double pingS = 15, double margin = 5) { SilentAfterS = 2 * pingS + margin; }

        /// <summary>Anything came down the stream (an event or a ping) at <paramref name="now"/> seconds.</summary>
        public void Heard(double now) { _last = now; }

        public bool Silent(double now) { return !double.IsNaN(_last) && now - _last > SilentAfterS; }

        /// <summary>How often to look: a few times within the silence that counts.</summary>
        public double CheckEveryS { get { return Math.Min(1.0, SilentAfterS / 4); } }
    }
}

// Server-Sent Events parsing for GET /v1/events/stream (the transport feeds it text as it arrives).
using System.Collections.Generic;
using System.Text;

namespace MRPoS.Core
{
    public sealed class ServerSentEvent
    {
        public string Id;
        public string Event = "message";
        public string Data;
    }

    public sealed class SseParser
    {
        readonly StringBuilder _line = new StringBuilder();
        readonly StringBuilder _data = new StringBuilder();
        string _id, _event;
        /// <summary>The last id seen: send it back as Last-Event-ID to resume after a reconnect.</summary>
        public string LastEventId { get; private set; }

        public List<ServerSentEvent> Feed(string chunk)
        {
            var events = new List<ServerSentEvent>();
            foreach (char c in chunk)
            {
                if (c == '\r') continue;
                if (c != '\n') { _line.Append(c); continue; }
                var line = _line.ToString();
                _line.Length = 0;
                if (line.Length == 0)
                {
                    if (_data.Length > 0)
                    {
                        var text = _data.ToString();
                        events.Add(new ServerSentEvent { Id = _id, Event = _event ?? "message", Data = text.Substring(0, text.Length - 1) });
                        if (_id != null) LastEventId = _id;
                    }
                    _data.Length = 0;
                    _id = null;
                    _event = null;
                    continue;
                }
                if (line[0] == ':') continue;  // a comment: the server's keep-alive
                int colon = line.IndexOf(':');
                string field = colon < 0 ? line : line.Substring(0, colon);
                string value = colon < 0 ? "" : line.Substring(colon + 1).TrimStart(' ');
                if (field == "data") _data.Append(value).Append('\n');
                else if (field == "id") _id = value;
                else if (field == "event") _event = value;
            }
            return events;
        }
    }
}

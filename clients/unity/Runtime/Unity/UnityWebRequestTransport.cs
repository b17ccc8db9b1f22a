using System.Threading.Tasks;
using MRPoS.Core;
using UnityEngine.Networking;

namespace MRPoS.Unity
{
    /// <summary>ITransport over UnityWebRequest, which works on HoloLens (UWP) where HttpClient may not.</summary>
    public sealed class UnityWebRequestTransport : ITransport
    {
        readonly string _baseUrl;

        public UnityWebRequestTransport(string baseUrl) { _baseUrl = baseUrl.TrimEnd('/'); }

        public Task<TransportResponse> SendAsync(TransportRequest request)
        {
            var done = new TaskCompletionSource<TransportResponse>();
            var www = new UnityWebRequest(_baseUrl + request.Path, request.Method) { downloadHandler = new DownloadHandlerBuffer() };
            if (request.Body != null)
            {
                www.uploadHandler = new UploadHandlerRaw(request.Body);
                www.SetRequestHeader("Content-Type", request.ContentType);
            }
            foreach (var h in request.Headers) www.SetRequestHeader(h.Key, h.Value);
            www.SendWebRequest().completed += _ =>
            {
                var response = new TransportResponse { Status = (int)www.responseCode, Body = www.downloadHandler.text ?? "" };
                var headers = www.GetResponseHeaders();
                if (headers != null) foreach (var h in headers) response.Headers[h.Key.ToLowerInvariant()] = h.Value;
                if (www.result == UnityWebRequest.Result.ConnectionError) response.Status = 0;
                www.Dispose();
                done.SetResult(response);
            };
            return done.Task;
        }
    }
}

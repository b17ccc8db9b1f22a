// multipart/form-data bodies, for POST /v1/interactions (audio + request JSON).
using System;
using System.IO;
using System.Text;

namespace MRPoS.Core
{
    public sealed class MultipartBody
    {
        readonly MemoryStream _body = new MemoryStream();
        public readonly string Boundary = "mrpos-" + Guid.NewGuid().ToString("N");

        public string ContentType { get { return "multipart/form-data; boundary=" + Boundary; } }

        public MultipartBody Field(string name, string value)
        {
            Write("--" + Boundary + "\r\nContent-Disposition: form-data; name=\"" + name + "\"\r\n\r\n");
            Write(value);
            Write("\r\n");
            return this;
        }

        public MultipartBody File(string name, string fileName, string contentType, byte[] data)
        {
            Write("--" + Boundary + "\r\nContent-Disposition: form-data; name=\"" + name + "\"; filename=\"" + fileName +
                  "\"\r\nContent-Type: " + contentType + "\r\n\r\n");
            _body.Write(data, 0, data.Length);
            Write("\r\n");
            return this;
        }

        public byte[] ToArray()
        {
            var end = Encoding.ASCII.GetBytes("--" + Boundary + "--\r\n");
            var all = _body.ToArray();
            var result = new byte[all.Length + end.Length];
            Buffer.BlockCopy(all, 0, result, 0, all.Length);
            Buffer.BlockCopy(end, 0, result, all.Length, end.Length);
            return result;
        }

        void Write(string s)
        {
            var bytes = Encoding.UTF8.GetBytes(s);
            _body.Write(bytes, 0, bytes.Length);
        }
    }
}

// Plain vector and rotation types, so that the core compiles without UnityEngine.
using System;
using System.Runtime.Serialization;

namespace MRPoS.Core
{
    [DataContract]
    public struct Vec3
    {
        [DataMember(Name = "x", Order = 0)] public double X;
        [DataMember(Name = "y", Order = 1)] public double Y;
        [DataMember(Name = "z", Order = 2)] public double Z;

        public Vec3(double x, double y, double z) { X = x; Y = y; Z = z; }

        public static Vec3 operator +(Vec3 a, Vec3 b) { return new Vec3(a.X + b.X, a.Y + b.Y, a.Z + b.Z); }
        public static Vec3 operator -(Vec3 a, Vec3 b) { return new Vec3(a.X - b.X, a.Y - b.Y, a.Z - b.Z); }
        public double FloorDistanceTo(Vec3 o) { return Math.Sqrt((X - o.X) * (X - o.X) + (Z - o.Z) * (Z - o.Z)); }
        public override string ToString() { return string.Format("({0:F3}, {1:F3}, {2:F3})", X, Y, Z); }
    }

    [DataContract]
    public struct Quat
    {
        [DataMember(Name = "x", Order = 0)] public double X;
        [DataMember(Name = "y", Order = 1)] public double Y;
        [DataMember(Name = "z", Order = 2)] public double Z;
        [DataMember(Name = "w", Order = 3)] public double W;

        public Quat(double x, double y, double z, double w) { X = x; Y = y; Z = z; W = w; }

        public static readonly Quat Identity = new Quat(0, 0, 0, 1);

        public static Quat operator *(Quat a, Quat b)
        {
            return new Quat(
                a.W * b.X + a.X * b.W + a.Y * b.Z - a.Z * b.Y,
                a.W * b.Y - a.X * b.Z + a.Y * b.W + a.Z * b.X,
                a.W * b.Z + a.X * b.Y - a.Y * b.X + a.Z * b.W,
                a.W * b.W - a.X * b.X - a.Y * b.Y - a.Z * b.Z);
        }

        public Quat Conjugate() { return new Quat(-X, -Y, -Z, W); }

        public Vec3 Rotate(Vec3 v)
        {
            var r = this * new Quat(v.X, v.Y, v.Z, 0) * Conjugate();
            return new Vec3(r.X, r.Y, r.Z);
        }

        /// <summary>Rotation about Unity's +y (yaw 0 faces +z, +90 degrees faces +x).</summary>
        public static Quat FromUnityYaw(double degrees)
        {
            double half = degrees * Math.PI / 360.0;
            return new Quat(0, Math.Sin(half), 0, Math.Cos(half));
        }

        /// <summary>Unity yaw of where this rotation turns +z, in degrees.</summary>
        public double UnityYaw()
        {
            double fx = 2 * (X * Z + W * Y), fz = 1 - 2 * (X * X + Y * Y);
            return Math.Atan2(fx, fz) * 180.0 / Math.PI;
        }
    }
}

// Frames: Unity world (the headset), the image target (what the API speaks), ROS (the robot).
namespace MRPoS.Core
{
    /// <summary>A pose of the Vuforia image target in Unity's world, as the tracker reports it.</summary>
    public struct TargetPose
    {
        public Vec3 Position;
        public Quat Rotation;

        public TargetPose(Vec3 position, Quat rotation) { Position = position; Rotation = rotation; }

        /// <summary>A world point in the target's frame (the API's frame).</summary>
        public Vec3 WorldToTarget(Vec3 world) { return Rotation.Conjugate().Rotate(world - Position); }

        public Vec3 TargetToWorld(Vec3 target) { return Rotation.Rotate(target) + Position; }

        public Quat WorldToTarget(Quat world) { return Rotation.Conjugate() * world; }

        public Quat TargetToWorld(Quat target) { return Rotation * target; }
    }

    /// <summary>Unity (x right, y up, z forward) to ROS (x forward, y left, z up), as ROS-TCP-Connector does.</summary>
    public static class RosAxes
    {
        public static Vec3 FromUnity(Vec3 p) { return new Vec3(p.Z, -p.X, p.Y); }
        public static Vec3 ToUnity(Vec3 p) { return new Vec3(-p.Y, p.Z, p.X); }
        public static Quat FromUnity(Quat q) { return new Quat(q.Z, -q.X, q.Y, -q.W); }
        public static Quat ToUnity(Quat q) { return new Quat(-q.Y, q.Z, q.X, -q.W); }
    }
}

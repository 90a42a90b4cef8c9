using System;
using System.IO;
using System.Text;

namespace Byoc
{
    /// <summary>Where a performer's range (and head-turn calibration, HeadTurnsPathFor) is kept: one JSON file (the library's format, written
    /// atomically by Tracker.SaveRange) per user id and adapter topology, beside the saved
    /// neutrals. The topology is in the name because a range only fits the blendshapes it
    /// was taken for: another adapter of the same names shares it, one of other names does
    /// not see it. No Unity API: the opening thread computes it.</summary>
    public static class RangeStore
    {
        public static string PathFor(string folder, string userId, string[] blendshapes)
        {
            if (folder == null) throw new ArgumentNullException("folder");
            if (blendshapes == null) throw new ArgumentNullException("blendshapes");
            string user = ByocAdapterAsset.Sanitize(string.IsNullOrEmpty(userId) ? "default" : userId);
            return Path.Combine(folder, "range_" + user + "_" + TopologyHash(blendshapes) + ".json");
        }

        /// <summary>A performer's head-turn calibration, beside their range: per user id only, since
        /// it describes their face, whatever the character.</summary>
        public static string HeadTurnsPathFor(string folder, string userId)
        {
            if (folder == null) throw new ArgumentNullException("folder");
            string user = ByocAdapterAsset.Sanitize(string.IsNullOrEmpty(userId) ? "default" : userId);
            return Path.Combine(folder, "head_turns_" + user + ".json");
        }

        /// <summary>FNV-1a (32 bits) of the names, one per line, in UTF-8: eight hex digits.</summary>
        public static string TopologyHash(string[] blendshapes)
        {
            uint h = 2166136261;
            foreach (byte b in Encoding.UTF8.GetBytes(string.Join("\n", blendshapes)))
            {
                h ^= b;
                h *= 16777619;
            }
            return h.ToString("x8");
        }
    }
}

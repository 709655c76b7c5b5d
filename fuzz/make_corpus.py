#!/usr/bin/env python3
"""Writes the seed corpora of the libFuzzer targets (fuzz/corpus/<target>/) from the tree's own
files and a few generated inputs. Run from anywhere: python3 fuzz/make_corpus.py. Inputs added
by fuzzing (scripts/fuzz.sh --merge) sit beside these seeds and are kept."""
import os
import shutil
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def copy(target, *paths):
    for p in paths:
        with open(os.path.join(ROOT, p), "rb") as f:
            put(target, "seed_" + p.replace("/", "_"), f.read())


def error_map_text(w, h, fx, k1, comment=True):
    """An error map in saveErrorMap's format: E of a radial lens, 4 decimals."""
    cx, cy = (w - 1) / 2.0, (h - 1) / 2.0
    rows_u, rows_v = [], []
    for y in range(h):
        ru, rv = [], []
        for x in range(w):
            nx, ny = (x - cx) / fx, (y - cy) / fx
            r2 = nx * nx + ny * ny
            ru.append("%.4f" % (fx * nx * k1 * r2))
            rv.append("%.4f" % (fx * ny * k1 * r2))
        rows_u.append("    " + ", ".join(ru))
        rows_v.append("    " + ", ".join(rv))
    head = "# Grid error map (seed)\n" if comment else ""
    return (head + "image_width: %d\nimage_height: %d\n" % (w, h) +
            "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [%g, 0, %g, 0, %g, %g, 0, 0, 1]\n" % (fx, cx, fx, cy) +
            "grid: {rows: 9, cols: 12, spacing: 0.05, distance: 0.6, nodes_used: 108}\n" +
            "error_u:\n  rows: %d\n  cols: %d\n  data: [\n%s\n  ]\n" % (h, w, ",\n".join(rows_u)) +
            "error_v:\n  rows: %d\n  cols: %d\n  data: [\n%s\n  ]\n" % (h, w, ",\n".join(rows_v)))


def bag_seeds():
    """Three tiny bags (uncompressed, bz2, lz4) of the replayer's input topics: two 8x6 mono8
    images with their camera_info, in chunks of about 300 bytes."""
    import rosbag
    import rospy
    from sensor_msgs.msg import CameraInfo, Image
    tmp = os.path.join(CORPUS, "bag", "tmp.bag")
    os.makedirs(os.path.dirname(tmp), exist_ok=True)
    for compression in ("none", "bz2", "lz4"):
        with rosbag.Bag(tmp, "w", compression=compression, chunk_threshold=300) as bag:
            for i in range(2):
                t = rospy.Time(100, i * 50000000)
                img = Image(height=6, width=8, encoding="mono8", step=8, data=bytes(range(i, 48 + i)))
                img.header.stamp = t
                info = CameraInfo(height=6, width=8, distortion_model="plumb_bob", D=[0.0] * 5)
                info.K = [7.0, 0, 3.5, 0, 7.0, 2.5, 0, 0, 1]
                info.P = [7.0, 0, 3.5, 0, 0, 7.0, 2.5, 0, 0, 0, 1, 0]
                info.header.stamp = t
                bag.write("/camera/image_raw", img, t)
                bag.write("/camera/camera_info", info, t)
        with open(tmp, "rb") as f:
            put("bag", "seed_%s.bag" % compression, f.read())
    os.remove(tmp)
    put("bag", "seed_magic_only.bag", b"#ROSBAG V2.0\n")


def main():
    copy("map", "maps/faculty.yaml", "maps/l_corridor.yaml", "test/data/maps/faculty_island.yaml",
         "test/data/maps/many_errors.yaml", "test/data/maps/twin_row.yaml", "test/data/maps/obstacle_corridor.yaml",
         "test/data/maps/empty.yaml", "test/data/maps/not_yaml.yaml")
    copy("scenario", "test/regression/faculty_corridor.yaml", "test/regression/t_junction.yaml",
         "test/regression/bright_non_lamps.yaml", "test/data/replay_smoke.yaml")
    put("error_map", "seed_radial_8x6.yaml", error_map_text(8, 6, 7.0, -0.2))
    put("error_map", "seed_flat_4x3.yaml", error_map_text(4, 3, 4.0, 0.0, comment=False))
    put("error_map", "seed_wrong_size.yaml", error_map_text(5, 4, 5.0, -0.1).replace("image_width: 5", "image_width: 6"))
    copy("camera_info", "config/camera_low.yaml", "config/camera_high.yaml")
    # binary camera_info records (leading 0): a plausible one and one of zeros
    rec = bytes([0, 1]) + struct.pack("<I", 352) + bytes([1]) + struct.pack("<I", 288) + bytes([0, 5])
    put("camera_info", "seed_binary_plausible.bin", rec + bytes(range(5, 120)))
    put("camera_info", "seed_binary_zeros.bin", bytes(64))
    # detector: 16 bytes of set-up (lens, threshold mode), then encoding, size, step, data size, fill
    def frame(setup, fmt, w, h, step_kind, size_kind, fill, pixels=b""):
        head = bytes(setup).ljust(16, b"\x02")
        body = bytes([fmt]) + struct.pack("<I", w - 1) + struct.pack("<I", h - 1) + bytes([step_kind, size_kind, fill])
        return head + body + pixels
    put("detector", "seed_mono_data.bin", frame([2, 2, 2, 2, 2, 2, 2, 2, 0x29, 160], 0, 64, 48, 0, 0, 0,
                                                bytes([20] * 200 + [250] * 40) * 3))
    put("detector", "seed_bright.bin", frame([2] * 8 + [0x01, 0], 1, 40, 30, 2, 0, 1))
    put("detector", "seed_dark.bin", frame([2] * 8 + [0x08, 0], 3, 33, 20, 1, 0, 2))
    put("detector", "seed_stripes.bin", frame([2] * 8 + [0x6b, 0, 30, 20, 10, 10, 40, 8], 4, 176, 144, 3, 0, 3))
    put("detector", "seed_bad_step.bin", frame([2] * 10, 2, 20, 10, 255, 0, 1))
    # localizer: odometry steps and lamp arrays
    loc = bytearray()
    for i in range(6):
        loc += bytes([0, 5, 0, 40, 5, 0, 0, 5, 0, 0])   # odometry
        loc += bytes([2, 5, 0, 0, 2]) + bytes([5, 0, 0] * 3 + [5, 0, 0, 0, 0, 0, 0, 0, 0, 0] * 4)  # 2 lamps
    put("localizer", "seed_drive.bin", bytes(loc))
    bag_seeds()
    put("localizer", "seed_global.bin", bytes([0, 5, 0, 40, 3, 2, 2, 2, 0, 4, 2, 2, 2, 2, 2, 2, 2, 2]))


if __name__ == "__main__":
    main()

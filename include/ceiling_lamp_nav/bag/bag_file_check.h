#pragma once
//! @file bag_file_check.h
//! @brief Structural check of a rosbag 2.0 file before Debian's rosbag library reads it
//! (ROS-free: no rosbag header, so the check is fuzzed with the core; fuzz/fuzz_bag.cpp).
//!
//! rosbag trusts the lengths and offsets of a bag: a truncated or corrupted file can make it read
//! past a buffer, allocate gigabytes or loop. checkBag walks every record of the file and refuses
//! it unless: the magic is "#ROSBAG V2.0"; every record's header and data lie inside the file and
//! every header field is "name=value" inside its header; the bag header names an index inside the
//! file (0 = unindexed: `rosbag reindex`); between the bag header and the index there are only
//! chunks (compression none, bz2 or lz4) and index data records, each index entry pointing at a
//! message record of the chunk before it (uncompressed chunks: that exact message record, with the
//! same connection; compressed chunks: an offset below the chunk's uncompressed size); the index
//! holds exactly conn_count connection records (a topic; type and md5sum in their data) and then
//! chunk_count chunk info records, each on a chunk of the file and naming known connections, and
//! nothing after them. Uncompressed chunks hold only message and connection records.
//! Not checked (what rosbag may still stumble on): the contents of bz2 and lz4 chunks, and the
//! message payloads themselves (deserialising them throws on an overrun).

#include <cstddef>
#include <cstdint>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief Empty when `data` (a whole bag file) is sound; otherwise the first problem found, with
//! the byte offset of the record it is in.
std::string checkBagBytes(const uint8_t* data, std::size_t size);

//! @brief The same on a file, read record by record (chunks one at a time, never the whole
//! file); "cannot read" when it cannot be opened. Names the file in the message.
std::string checkBagFile(const std::string& path);

}  // namespace ceiling_lamp_nav

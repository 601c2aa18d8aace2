#pragma once
// Frame ranges and output patterns for the batch renderer (job/batch.h).
//
//   "1-240"       frames 1 to 240
//   "1-240:2"     every second frame: 1, 3, ..., 239
//   "1,5,10-20"   a list of frames and ranges, in the order given
//
// Output patterns name one file per frame: a run of '#' is replaced by the frame number padded
// with zeros to the run's length (as Blender does; a wider number is written whole), and a
// printf field "%d" or "%0Nd" by the number padded to N digits.

#include <string>
#include <vector>

namespace mdlc::job {

/// The frames of a range, in the order given. Throws mdlc::Error (naming --frames and the bad
/// part) for an empty range or item, a non-number, a negative frame, an end before its start
/// ("5-1"), a missing end ("1-"), a step below 1, or a frame that appears twice (overlapping
/// items).
std::vector<int> parseFrames(const std::string& text);

/// The frames written back compactly ("1-10,12,20-30:2" style, runs of step 1 as "a-b").
std::string formatFrames(const std::vector<int>& frames);

/// True when the pattern has a frame field ('#' run, "%d" or "%0Nd").
bool hasFrameField(const std::string& pattern);

/// The pattern with its frame fields replaced by `frame`. A pattern without a field is
/// returned as it is.
std::string expandPattern(const std::string& pattern, int frame);

/// The frames split into consecutive chunks of at most `size` frames (the farm's array tasks).
std::vector<std::vector<int>> chunkFrames(const std::vector<int>& frames, int size);

}  // namespace mdlc::job

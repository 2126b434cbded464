// Runs a reader in a child process, for formats whose parsing library is not safe
// on damaged files. libhdf5 (1.10) reads past buffers and divides by zero on some
// malformed files instead of returning an error; in a child process such a crash
// becomes a clear "damaged file" message and the caller (a workstation with
// unsaved annotations, a batch job) keeps running.
//
// The child opens the file with `create`, decodes it, and streams what it finds
// (header facts, event batches, sub-pixel positions, triggers, IMU samples,
// progress, final status) through a pipe; the parent hands it to its sink as an
// in-process reader would. Cancelling kills the child.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "engine/io/reader.h"

namespace saccade::io {

using ReaderFactory = std::function<Result<std::unique_ptr<EventReader>>(const std::string&, const ReadOptions&)>;

// `library` names the parser in messages ("libhdf5"). The header is read in a
// child at once (so a file that crashes the parser there fails here); decode()
// starts a second child that reads the header again and decodes.
Result<std::unique_ptr<EventReader>> CreateIsolatedReader(const std::string& path, const ReadOptions& opts,
                                                          ReaderFactory create, const std::string& library);

// Runs `work` in a child process and returns its status; a child that crashes
// gives "PATH: LIBRARY crashed reading the file (...)". For checking a file with
// such a library once before using it in process (HDF5 frame files, read frame
// by frame while scrubbing, where a child per frame would be too slow).
Status RunIsolated(const std::function<Status()>& work, const std::string& path, const std::string& library);

}  // namespace saccade::io

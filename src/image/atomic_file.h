#pragma once
// Internal to the image module: the temporary-file-then-rename protocol shared by every writer.
//
// A writer creates a TempFile for its destination, writes the complete file to temp.path(), and
// calls commit(). commit() flushes the file to disk and renames it over the destination, which
// POSIX makes atomic within one directory: readers see either the old file or the new one, never
// a partial one. If commit() is never reached (an exception, a failed close), the destructor
// removes the temporary file, so a failed write leaves the directory as it was. While it exists
// the temporary file is registered with core/cancel.h, whose forced exit on a signal removes it.

#include <filesystem>
#include <string>

namespace mdlc::image::detail {

class TempFile {
  public:
    /// Chooses DIR/.NAME.PID.N.tmp<ext> next to dest (ext such as ".exr", so that libraries
    /// picking a format by extension see the right one). Nothing is created yet.
    TempFile(const std::string& dest, const std::string& ext);
    ~TempFile();
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;

    const std::string& path() const { return tmp_; }
    const std::string& dest() const { return dest_; }

    /// fsync()s the temporary file and renames it onto the destination. Throws mdlc::Error
    /// naming the destination; the temporary file is removed on failure.
    void commit();

  private:
    std::string dest_, tmp_;
    bool committed_ = false;
    int tempHandle_ = -1;  ///< registerTempFile's handle (core/cancel.h)
};

}  // namespace mdlc::image::detail

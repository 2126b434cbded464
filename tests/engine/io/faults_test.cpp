// Faults while saving: a full disk (the process's file-size limit, which fails a
// write past it with EFBIG exactly where a full disk fails with ENOSPC) and a
// read-only folder (as an unprivileged user, since root writes anywhere). Every
// save must fail with a message naming the file and the reason, leave the
// previous file byte for byte, and leave no temporary file behind; opening a
// recording whose cache cannot be written still works, from memory.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>

#include "calibration/rig_files.h"
#include "engine/annot/annotation_store.h"
#include "engine/annot/formats.h"
#include "engine/annot/saccade_json.h"
#include "engine/core/atomic_file.h"
#include "engine/io/boxes.h"
#include "engine/io/open.h"
#include "engine/io/writers.h"
#include "engine/session/session_file.h"
#include "tests/support/annotation_sets.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;

// While alive, no file of this process may grow beyond `bytes`.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);  // fail the write instead of killing the process
    rlimit l = old_;
    l.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &l);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    ::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  sighandler_t old_handler_;
};

// Files in `dir` other than `keep` (a temporary left behind would show here).
std::vector<std::string> Others(const std::string& dir, const std::string& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) out.push_back(e.path().filename().string());
  return out;
}

struct Save {
  const char* name;
  std::string file;
  std::function<Status(const std::string&)> write;
};

Status Export(const std::string& path, annot::Format f) {
  auto r = annot::ExportAnnotations(test::SyntheticAnnotations(), path, f);
  return r.ok() ? Status::Ok() : r.status();
}

std::vector<Save> EverySave() {
  SessionFile session;
  session.sources["events"] = "events.raw";
  session.sources["rgb"] = "frames";
  session.annotations = "boxes.csv";
  std::vector<io::Box> boxes;
  for (int i = 0; i < 200; ++i) {
    io::Box b;
    b.t_us = 1000 * i;
    b.track_id = i % 7;
    b.label = "car";
    b.x = 10 + i, b.y = 20, b.w = 30, b.h = 40;
    boxes.push_back(b);
  }
  Rig rig;
  rig.event_camera = CameraModel(640, 480, 500, 500, 320, 240);
  rig.rgb_camera = CameraModel(1280, 720, 900, 900, 640, 360);
  static const auto events = test::RandomEvents(20000, 640, 480, 0, 1'000'000, 3);
  const auto input = [] {
    io::WriteInput in;
    in.events = EventSpan(events.data(), events.size());
    in.width = 640, in.height = 480;
    return in;
  };
  return {
      {"session", "s.saccade", [session](const std::string& p) { return WriteSessionFile(p, session); }},
      {"boxes csv", "boxes.csv", [boxes](const std::string& p) { return io::WriteBoxesCsv(p, boxes); }},
      {"rig json", "rig.json", [rig](const std::string& p) { return calib::WriteRigFile(p, rig); }},
      {"rig opencv", "rig.yml", [rig](const std::string& p) { return calib::WriteRigFile(p, rig); }},
      {"rig kalibr", "camchain.yaml", [rig](const std::string& p) { return calib::WriteRigFile(p, rig); }},
      {"events csv", "cut.csv", [input](const std::string& p) { return io::WriteByExtension(p, input()); }},
      {"events raw", "cut.raw", [input](const std::string& p) { return io::WriteByExtension(p, input()); }},
      {"events h5", "cut.h5", [input](const std::string& p) { return io::WriteByExtension(p, input()); }},
      // Annotations: the workstation's save (a changed file on disk would be a
      // conflict, so it is forced here), then the single-file exports.
      {"annotations", "a.json", [](const std::string& p) {
         return annot::SaveAnnotations(p, test::SyntheticAnnotations(), {}, /*force=*/true, nullptr);
       }},
      {"annotations coco", "coco.json", [](const std::string& p) { return Export(p, annot::Format::kCoco); }},
      {"annotations cvat", "a.xml", [](const std::string& p) { return Export(p, annot::Format::kCvatVideo); }},
      {"annotations npy", "a_bbox.npy", [](const std::string& p) { return Export(p, annot::Format::kNpy); }},
      {"annotations csv", "a_boxes.csv", [](const std::string& p) { return Export(p, annot::Format::kBoxesCsv); }},
  };
}

TEST(FaultsTest, AFullDiskKeepsThePreviousFileAndLeavesNoTemporary) {
  for (const Save& s : EverySave()) {
    SCOPED_TRACE(s.name);
    const std::string dir = test::ScratchDir(s.file);
    const std::string path = dir + "/" + s.file;
    test::WriteFile(path, "the previous version\n");
    Status st;
    {
      const FileSizeLimit full(64);  // every one of these saves is larger
      st = s.write(path);
    }
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.code(), StatusCode::kIoError) << st.ToString();
    EXPECT_NE(st.message().find(path), std::string::npos) << st.message();
    EXPECT_NE(st.message().find("File too large"), std::string::npos) << st.message();
    EXPECT_EQ(test::ReadFile(path), "the previous version\n");
    EXPECT_EQ(Others(dir, s.file), std::vector<std::string>{});
    // With room again, the same save goes through.
    ASSERT_TRUE(s.write(path).ok());
    EXPECT_NE(test::ReadFile(path), "the previous version\n");
  }
}

// The annotation editor's promise on a full disk: the save fails and says why,
// the file on disk stays as it was, the edits stay in the document and in the
// journal (written before the disk filled), and the next save goes through.
TEST(FaultsTest, AFullDiskDuringAnAnnotationSaveKeepsTheEditsInMemoryAndInTheJournal) {
  const std::string dir = test::ScratchDir("annot_full");
  const std::string path = dir + "/a.json";
  annot::DiskStamp stamp;
  ASSERT_TRUE(annot::SaveAnnotations(path, test::SyntheticAnnotations(), {}, false, &stamp).ok());
  const std::string before = test::ReadFile(path);
  annot::Document doc(test::SyntheticAnnotations());
  annot::Journal journal;
  ASSERT_TRUE(journal.start(annot::JournalPathFor(path), stamp).ok());
  doc.on_change = [&](const annot::Command& c) { ASSERT_TRUE(journal.append(c).ok()); };
  ASSERT_TRUE(doc.remove(7, "Delete"));
  annot::Object o = *doc.annotations().object(3);
  annot::SetBoxAt(&o, 100000, {5, 5, 20, 20});
  ASSERT_TRUE(doc.put(o, "Move"));
  ASSERT_TRUE(journal.sync().ok());
  Status st;
  {
    const FileSizeLimit full(64);
    st = annot::SaveAnnotations(path, doc.annotations(), stamp, false, &stamp);
  }
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(st.message().find("File too large"), std::string::npos) << st.message();
  EXPECT_EQ(test::ReadFile(path), before);
  EXPECT_EQ(Others(dir, "a.json"), std::vector<std::string>{"a.json.journal"});
  EXPECT_TRUE(doc.modified());
  EXPECT_FALSE(doc.annotations().object(7));
  auto r = annot::RecoverJournal(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->annotations, doc.annotations());
  ASSERT_TRUE(annot::SaveAnnotations(path, doc.annotations(), stamp, false, &stamp).ok());
  EXPECT_EQ(*annot::ReadSaccadeJson(path), doc.annotations());
}

// Runs `check` as an unprivileged user when this process is root (root ignores
// folder permissions); its exit status says whether it held.
bool Unprivileged(const std::function<bool()>& check) {
  if (::geteuid() != 0) return check();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(2);
    ::_exit(check() ? 0 : 1);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) && WEXITSTATUS(st) == 0;
}

TEST(FaultsTest, AReadOnlyFolderKeepsThePreviousFile) {
  for (const Save& s : EverySave()) {
    SCOPED_TRACE(s.name);
    const std::string dir = test::ScratchDir(s.file);
    const std::string path = dir + "/" + s.file;
    test::WriteFile(path, "the previous version\n");
    ::chmod(dir.c_str(), 0555);
    const bool held = Unprivileged([&] {
      const Status st = s.write(path);
      if (st.ok() || st.code() != StatusCode::kIoError) return false;
      if (st.message().find("Permission denied") == std::string::npos || st.message().find(path) == std::string::npos) {
        std::fprintf(stderr, "%s\n", st.message().c_str());
        return false;
      }
      return true;
    });
    ::chmod(dir.c_str(), 0755);
    EXPECT_TRUE(held);
    EXPECT_EQ(test::ReadFile(path), "the previous version\n");
    EXPECT_EQ(Others(dir, s.file), std::vector<std::string>{});
  }
}

TEST(FaultsTest, ACacheThatCannotBeWrittenFallsBackToMemoryWithAWarning) {
  const std::string dir = test::ScratchDir("");
  const auto ev = test::RandomEvents(200000, 640, 480, 0, 2'000'000, 5);
  const std::string src = dir + "/rec.raw";
  test::WriteFile(src, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(ev)));
  io::OpenOptions opts;
  opts.cache_dir = dir + "/cache";
  fs::create_directories(opts.cache_dir);
  Result<std::unique_ptr<io::Recording>> r = Status::Failure("not run");
  {
    const FileSizeLimit full(1 << 20);  // the cache needs 3.2 MB
    r = io::OpenRecording(src, opts);
  }
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE((*r)->events.is_mapped()) << (*r)->cache_path << " " << fs::file_size((*r)->cache_path);
  EXPECT_EQ((*r)->events.size(), ev.size());
  EXPECT_EQ((*r)->cache_path, "");
  ASSERT_FALSE((*r)->info.warnings.empty());
  EXPECT_NE((*r)->info.warnings.back().find("File too large"), std::string::npos) << (*r)->info.warnings.back();
  EXPECT_NE((*r)->info.warnings.back().find("in memory"), std::string::npos);
  EXPECT_TRUE(fs::is_empty(opts.cache_dir));  // no partial cache, no temporary
}

}  // namespace
}  // namespace saccade

#include "engine/annot/annotation_store.h"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "engine/annot/saccade_json.h"
#include "tests/support/annotation_sets.h"
#include "tests/support/test_data.h"

namespace saccade::annot {
namespace {

namespace fs = std::filesystem;

std::string Scratch(const std::string& name) { return test::ScratchDir("annot_store") + "/" + name; }

Object Moved(int64_t id, double x) {
  Object o;
  o.id = id;
  o.label = "car";
  o.kind = ObjectKind::kShape;
  o.keyframes = {{0, {x, 10, 20, 20}}};
  return o;
}

TEST(AnnotationStoreTest, SaveIsAtomicAndRefusesToOverwriteOthersChanges) {
  const std::string path = Scratch("a.json");
  auto empty = StampOf(path);
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->exists);
  DiskStamp st;
  const Annotations a = test::SyntheticAnnotations();
  ASSERT_TRUE(SaveAnnotations(path, a, *empty, false, &st).ok());
  EXPECT_TRUE(st.exists);
  EXPECT_EQ(*ReadSaccadeJson(path), a);
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // Saving again from the stamp we got is fine.
  ASSERT_TRUE(SaveAnnotations(path, a, st, false, &st).ok());
  // Someone else writes the file: our next save is a conflict and leaves theirs.
  std::ofstream(path) << "{\"theirs\": true}\n";
  Annotations mine = a;
  mine.objects.pop_back();
  Status s = SaveAnnotations(path, mine, st, false, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kConflict);
  EXPECT_NE(s.message().find("was changed on disk since it was opened"), std::string::npos);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "{\"theirs\": true}");
  // Unless the user says to overwrite.
  ASSERT_TRUE(SaveAnnotations(path, mine, st, true, &st).ok());
  EXPECT_EQ(*ReadSaccadeJson(path), mine);
  // Invalid annotations are never written.
  mine.objects[0].keyframes[0].box.w = -1;
  EXPECT_EQ(SaveAnnotations(path, mine, st, false, nullptr).code(), StatusCode::kBadInput);
}

TEST(AnnotationStoreTest, JournalReplaysEditsOnTheSavedFile) {
  const std::string path = Scratch("j.json");
  DiskStamp st;
  ASSERT_TRUE(SaveAnnotations(path, test::SyntheticAnnotations(), DiskStamp{}, false, &st).ok());
  Document doc(*ReadSaccadeJson(path));
  Journal j;
  ASSERT_TRUE(j.start(JournalPathFor(path), st).ok());
  doc.on_change = [&](const Command& c) { ASSERT_TRUE(j.append(c).ok()); };
  EXPECT_FALSE(HasJournal(path));
  ASSERT_TRUE(doc.put(Moved(30, 5), "Draw"));
  ASSERT_TRUE(doc.remove(7, "Delete"));
  std::vector<Label> labels = doc.annotations().labels;
  labels[0].color = "#000000";
  ASSERT_TRUE(doc.set_labels(labels, "Colour"));
  ASSERT_TRUE(doc.undo());  // the colour again
  ASSERT_TRUE(j.sync().ok());
  EXPECT_TRUE(HasJournal(path));
  auto r = RecoverJournal(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->commands, 4u);
  EXPECT_FALSE(r->torn_tail);
  EXPECT_EQ(r->annotations, doc.annotations());

  // A line cut short by a crash is skipped, the rest recovered.
  { std::ofstream(JournalPathFor(path), std::ios::app) << "{\"seq\": 5, \"edits\": [{\"id\": 1, \"aft"; }
  r = RecoverJournal(path);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->torn_tail);
  EXPECT_EQ(r->annotations, doc.annotations());

  // A journal written on another version of the file is not applied to this one.
  Annotations other = test::SyntheticAnnotations();
  other.objects.clear();
  ASSERT_TRUE(SaveAnnotations(path, other, st, false, nullptr).ok());
  r = RecoverJournal(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kConflict);
  j.discard();
  EXPECT_FALSE(fs::exists(JournalPathFor(path)));

  // Header values of the wrong type are refused, not thrown (fuzz-annot).
  { std::ofstream(JournalPathFor(path)) << "{\"journal\": 5}\n{\"edits\": []}\n"; }
  r = RecoverJournal(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), JournalPathFor(path) + ":1: not a Saccade annotation journal");
  { std::ofstream(JournalPathFor(path)) << "{\"journal\": \"" << kSaccadeFormatTag << "\", \"base_exists\": \"yes\"}\n"; }
  r = RecoverJournal(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kConflict);
  fs::remove(JournalPathFor(path));
  { std::ofstream(path) << "{\"format\": 5, \"version\": 1}"; }
  auto a = ReadSaccadeJson(path);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("'format' is not"), std::string::npos) << a.status().message();
}

// A child process makes a burst of edits, journalling each one as the
// workstation does (written at once, synced every half second), and is killed
// in the middle. Recovery must hold every edit made more than 1 s before the
// kill; in fact it holds every edit the child finished.
TEST(AnnotationStoreTest, CrashDuringABurstOfEditsLosesNothingOlderThanASecond) {
  const std::string path = Scratch("crash.json");
  fs::remove(path);
  fs::remove(JournalPathFor(path));
  Annotations base;
  base.labels = {{"car", "#ff0000", {}}};
  DiskStamp st;
  ASSERT_TRUE(SaveAnnotations(path, base, DiskStamp{}, false, &st).ok());
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  using Clock = std::chrono::steady_clock;
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(pipefd[0]);
    Document doc(base);
    Journal j;
    if (!j.start(JournalPathFor(path), st).ok()) _exit(2);
    doc.on_change = [&](const Command& c) { (void)j.append(c); };
    auto last_sync = Clock::now();
    for (int64_t i = 0;; ++i) {
      doc.put(Moved(1 + i % 40, static_cast<double>(i % 300)), "Move");
      if (Clock::now() - last_sync > std::chrono::milliseconds(500)) {
        (void)j.sync();
        last_sync = Clock::now();
      }
      // Tell the parent which edit is done and when (ns since the epoch of steady_clock).
      const int64_t msg[2] = {i, Clock::now().time_since_epoch().count()};
      if (write(pipefd[1], msg, sizeof msg) != sizeof msg) _exit(3);
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
  }
  close(pipefd[1]);
  std::vector<std::pair<int64_t, int64_t>> done;  // edit index, time
  const auto start = Clock::now();
  while (Clock::now() - start < std::chrono::milliseconds(1600)) {
    int64_t msg[2];
    if (read(pipefd[0], msg, sizeof msg) != sizeof msg) break;
    done.emplace_back(msg[0], msg[1]);
  }
  kill(pid, SIGKILL);
  const int64_t kill_ns = Clock::now().time_since_epoch().count();
  int status = 0;
  waitpid(pid, &status, 0);
  close(pipefd[0]);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GT(done.size(), 200u);

  auto r = RecoverJournal(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  int64_t older = -1;
  for (const auto& [i, t] : done)
    if (t < kill_ns - 1000000000LL) older = i;
  ASSERT_GE(older, 0);
  EXPECT_GE(static_cast<int64_t>(r->commands), older + 1);
  EXPECT_GE(r->commands, done.size());  // every finished edit was on disk
  // And the recovered content is exactly the first `commands` edits.
  Annotations expect = base;
  for (int64_t i = 0; i < static_cast<int64_t>(r->commands); ++i) {
    Command c;
    c.edits.push_back({1 + i % 40, std::nullopt, Moved(1 + i % 40, static_cast<double>(i % 300))});
    ApplyAfter(c, &expect);
  }
  EXPECT_EQ(r->annotations, expect);
}

}  // namespace
}  // namespace saccade::annot

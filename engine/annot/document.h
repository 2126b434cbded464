// An annotation document with undo and redo. Every change is a Command: the
// objects (and, when changed, the label set or cameras) before and after it, so
// undo restores exactly and the journal can replay the "after" states.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/annot/annotation.h"

namespace saccade::annot {

struct ObjectEdit {
  int64_t id = 0;
  std::optional<Object> before, after;  // nullopt: absent (added / removed)
};

struct Command {
  std::string name;  // what the user did, for the Edit menu ("Move box", "Delete 3 objects")
  std::vector<ObjectEdit> edits;
  std::optional<std::vector<Label>> labels_before, labels_after;
  std::optional<std::vector<CameraInfo>> cameras_before, cameras_after;
  bool empty() const { return edits.empty() && !labels_after && !cameras_after; }
};

class Document {
 public:
  Document() = default;
  explicit Document(Annotations a) : a_(std::move(a)) {}

  const Annotations& annotations() const { return a_; }

  // Applies `c`, clears the redo stack and notifies. Commands that change
  // nothing are dropped (returns false).
  bool apply(Command c);
  bool undo();
  bool redo();
  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  std::string undo_name() const { return undo_.empty() ? std::string() : undo_.back().name; }
  std::string redo_name() const { return redo_.empty() ? std::string() : redo_.back().name; }

  // Replaces everything as one undoable command (imports, "revert").
  bool replace_all(const Annotations& a, const std::string& name);

  // Helpers that build and apply a one-object command.
  bool put(const Object& after, const std::string& name);  // add or replace
  bool remove(int64_t id, const std::string& name);
  bool set_labels(const std::vector<Label>& labels, const std::string& name);
  bool set_cameras(const std::vector<CameraInfo>& cameras, const std::string& name);
  // Replaces the whole content without undo history: a load (saved = true) or a
  // recovery from the journal (saved = false: it still needs saving).
  void reset(Annotations a, bool saved = true);

  // Increases on every change (apply, undo, redo, reset).
  uint64_t revision() const { return revision_; }
  // Revision at the last save (mark_saved); modified() when they differ.
  void mark_saved() { saved_revision_ = revision_; }
  bool modified() const { return revision_ != saved_revision_; }

  // Called after every change with the command as applied (an undo passes the
  // inverse command), so listeners see only "after" states.
  std::function<void(const Command&)> on_change;

 private:
  void run(const Command& c);  // sets the "after" side of c
  static Command Inverse(const Command& c);
  Annotations a_;
  std::vector<Command> undo_, redo_;
  uint64_t revision_ = 0, saved_revision_ = 0;
};

// Applies only the "after" side of a command (journal replay).
void ApplyAfter(const Command& c, Annotations* a);

}  // namespace saccade::annot

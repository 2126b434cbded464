// saccade-cli convert IN OUT [--from T_US] [--to T_US] [--encoding evt2|evt3]
// [--compression none|gzip|lz4|zstd] [--sync]: rewrite a recording (or a cut of
// it) in the format OUT's extension names.
#include <limits>

#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/io/reader.h"
#include "engine/session/session_file.h"
#include "engine/io/writers.h"

namespace saccade::cli {

namespace {

class ConvertCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("convert", "Convert a recording (or the cut --from..--to) to .csv, .txt, .h5 or .raw (EVT 2.0 / 3.0)");
    sub_->add_option("IN", in_, "Input recording")->required();
    sub_->add_option("OUT", out_, "Output file; the writer is chosen by its extension")->required();
    sub_->add_option("--from", from_, "First microsecond to keep (default: start)");
    sub_->add_option("--to", to_, "First microsecond not to keep (default: end)");
    sub_->add_option("--encoding", write_.encoding, "RAW output: evt2 (EVT 2.0) or evt3 (EVT 3.0)")
        ->capture_default_str();
    sub_->add_option("--compression", write_.compression,
                     "HDF5 output: none, gzip (built into HDF5), lz4 or zstd (Blosc; both through the HDF5 filter plugins)")
        ->capture_default_str();
    sub_->add_flag("--sync", write_.sync, "Wait until the output is on disk before returning");
    AddInputOptions(sub_, &input_);
  }

  int Run() override {
    if (to_ <= from_) return Fail(Status::InvalidArgument("--to must be after --from"));
    if (Status st = write_.Check(); !st.ok()) return Fail(st);
    const std::string ext = io::LowerExtension(out_);
    if (write_.encoding != "evt2" && ext != ".raw")
      return Fail(Status::InvalidArgument("--encoding applies to .raw output only"));
    if (write_.compression != "none" && ext != ".h5" && ext != ".hdf5")
      return Fail(Status::InvalidArgument("--compression applies to .h5 / .hdf5 output only"));
    // Without the cache, every format goes out as the decoder gives the events:
    // the recording is never held in memory.
    const bool text = ext == ".csv" || ext == ".txt", hdf5 = ext == ".h5" || ext == ".hdf5", raw = ext == ".raw";
    if (input_.no_cache && (text || hdf5 || raw) && !IsSessionFile(in_) && !io::IsCacheFile(in_)) {
      if (Status st = ApplyInputArgs(input_); !st.ok()) return Fail(st);
      TerminalProgress line(ctx_.err);
      const io::ReadOptions& read = input_.open.read;
      auto n = text   ? io::DecodeToCsv(in_, read, out_, from_, to_, write_, line.progress())
               : hdf5 ? io::DecodeToHdf5(in_, read, out_, from_, to_, write_, line.progress())
                      : io::DecodeToRaw(in_, read, out_, from_, to_, write_, line.progress());
      if (!n.ok()) return Fail(n.status());
      ctx_.out << "wrote " << *n << " events to " << out_ << "\n";
      return kExitOk;
    }
    auto rec = OpenInput(in_, input_, ctx_.err);
    if (!rec.ok()) return Fail(rec.status());
    const io::WriteInput w = io::SliceForWriting(**rec, from_, to_);
    const Status st = io::WriteByExtension(out_, w, write_);
    if (!st.ok()) return Fail(st);
    ctx_.out << "wrote " << w.events.size() << " events";
    if (!w.triggers.empty()) ctx_.out << ", " << w.triggers.size() << " triggers";
    if (!w.imu.empty()) ctx_.out << ", " << w.imu.size() << " IMU samples";
    ctx_.out << " to " << out_ << "\n";
    return kExitOk;
  }

 private:
  std::string in_, out_;
  int64_t from_ = std::numeric_limits<int64_t>::min();
  int64_t to_ = std::numeric_limits<int64_t>::max();
  InputArgs input_;
  io::WriteOptions write_;
};

}  // namespace

std::unique_ptr<Command> MakeConvertCommand(CommandContext ctx) { return std::make_unique<ConvertCommand>(ctx); }

}  // namespace saccade::cli

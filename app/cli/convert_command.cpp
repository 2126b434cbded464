// saccade-cli convert IN OUT [--from T_US] [--to T_US]: rewrite a recording (or
// a cut of it) in the format OUT's extension names.
#include <limits>

#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/io/writers.h"

namespace saccade::cli {

namespace {

class ConvertCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("convert", "Convert a recording (or the cut --from..--to) to .csv, .txt, .h5 or .raw (EVT 2.0)");
    sub_->add_option("IN", in_, "Input recording")->required();
    sub_->add_option("OUT", out_, "Output file; the writer is chosen by its extension")->required();
    sub_->add_option("--from", from_, "First microsecond to keep (default: start)");
    sub_->add_option("--to", to_, "First microsecond not to keep (default: end)");
    AddInputOptions(sub_, &input_);
  }

  int Run() override {
    if (to_ <= from_) return Fail(Status::InvalidArgument("--to must be after --from"));
    auto rec = OpenInput(in_, input_, ctx_.err);
    if (!rec.ok()) return Fail(rec.status());
    const io::WriteInput w = io::SliceForWriting(**rec, from_, to_);
    const Status st = io::WriteByExtension(out_, w);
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
};

}  // namespace

std::unique_ptr<Command> MakeConvertCommand(CommandContext ctx) { return std::make_unique<ConvertCommand>(ctx); }

}  // namespace saccade::cli

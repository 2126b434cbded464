#include "app/cli/commands.h"

namespace saccade::cli {

int Command::Fail(const Status& st) const {
  ctx_.err << "saccade-cli " << (sub_ ? sub_->get_name() : std::string()) << ": " << st.message() << "\n";
  return ExitCodeFor(st.code());
}

std::unique_ptr<Command> MakeInfoCommand(CommandContext ctx);
std::unique_ptr<Command> MakeConvertCommand(CommandContext ctx);
std::unique_ptr<Command> MakeCacheCommand(CommandContext ctx);
std::unique_ptr<Command> MakeDemoCommand(CommandContext ctx);
std::unique_ptr<Command> MakeRenderCommand(CommandContext ctx);
std::unique_ptr<Command> MakeTtcCommand(CommandContext ctx);
std::unique_ptr<Command> MakeCalibrateCommand(CommandContext ctx);
std::unique_ptr<Command> MakeEvalCommand(CommandContext ctx);
std::unique_ptr<Command> MakeDetectCommand(CommandContext ctx);
std::unique_ptr<Command> MakeAnnotCommand(CommandContext ctx);
std::unique_ptr<Command> MakeBatchCommand(CommandContext ctx);
std::unique_ptr<Command> MakeTrainDetectorCommand(CommandContext ctx);
std::unique_ptr<Command> MakeServeCommand(CommandContext ctx);
std::unique_ptr<Command> MakeRecordCommand(CommandContext ctx);

std::vector<std::unique_ptr<Command>> MakeCommands(CommandContext ctx) {
  std::vector<std::unique_ptr<Command>> c;
  c.push_back(MakeInfoCommand(ctx));
  c.push_back(MakeConvertCommand(ctx));
  c.push_back(MakeCacheCommand(ctx));
  c.push_back(MakeDemoCommand(ctx));
  c.push_back(MakeRenderCommand(ctx));
  c.push_back(MakeTtcCommand(ctx));
  c.push_back(MakeCalibrateCommand(ctx));
  c.push_back(MakeDetectCommand(ctx));
  c.push_back(MakeTrainDetectorCommand(ctx));
  c.push_back(MakeEvalCommand(ctx));
  c.push_back(MakeAnnotCommand(ctx));
  c.push_back(MakeBatchCommand(ctx));
  c.push_back(MakeServeCommand(ctx));
  c.push_back(MakeRecordCommand(ctx));
  return c;
}

}  // namespace saccade::cli

#pragma once
/// A board image's table of `key=value` words (boards/common/include/lieact/board/options.hpp)
/// as CLI11 options of a Linux program (lieact_controller): each word is an option
/// `--<key> <unit>` with its range and default in --help, and the word form `key=value` the
/// scripts pass stays valid (rewritten to `--key=value` before CLI11 reads the line). A word
/// whose key is not in the table is left as it is, so CLI11 refuses it (status 2). After the
/// parse the given values are read into the table's own parser (`Words`), so that the program
/// reads its words the same way as the board images do.
#include <lieact/board/options.hpp>
#include <lieact/host/cli.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace lieact::host::cli {

template <std::size_t N>
class BoardWords {
 public:
  explicit BoardWords(const board::options::Option (&table)[N]) : table_(table), words_(table) {}

  /// Adds one option per word of the table to `app`.
  void add_to(App& app) {
    for (std::size_t i = 0; i < N; ++i) {
      const board::options::Option& o = table_[i];
      const std::string name = std::string("--") + o.name;
      const std::string unit = o.unit[0] != '\0' ? o.unit : (o.kind == board::options::Kind::Number ? "n" : "text");
      const std::string help = std::string(o.help) + " (also the word " + o.name +
                               (o.kind == board::options::Kind::Flag ? ")" : "=<" + unit + ">)");
      if (o.kind == board::options::Kind::Flag) {
        options_[i] = app.add_flag(name, help)->multi_option_policy(CLI::MultiOptionPolicy::Throw);
        continue;
      }
      text_[i] = std::to_string(o.def);
      // Given twice is a usage error, as on the boards (the table's parser refuses it there).
      CLI::Option* opt = app.add_option(name, text_[i], help)->multi_option_policy(CLI::MultiOptionPolicy::Throw);
      if (o.kind == board::options::Kind::Number) {
        opt->capture_default_str()->transform(whole(o.min, o.max))->type_name("<" + unit + ">");
      } else {
        text_[i].clear();
        opt->type_name("<text>");
      }
      options_[i] = opt;
    }
  }

  /// The command line with every `key=value` word of the table rewritten as `--key=value`
  /// (argv[0] kept). Pass `argv()` / `argc()` of the result to App::parse_args.
  void rewrite(int argc, char** argv) {
    args_.clear();
    for (int i = 0; i < argc; ++i) {
      std::string a = argv[i];
      const std::size_t eq = a.find('=');
      if (i > 0 && a.size() > 0 && a[0] != '-' && eq != std::string::npos && known(a.substr(0, eq))) a = "--" + a;
      else if (i > 0 && a[0] != '-' && eq == std::string::npos && known(a) && flag(a)) a = "--" + a;
      args_.push_back(a);
    }
    ptrs_.clear();
    for (std::string& s : args_) ptrs_.push_back(s.data());
    ptrs_.push_back(nullptr);
  }
  int argc() const { return static_cast<int>(args_.size()); }
  char** argv() { return ptrs_.data(); }

  /// After App::parse_args: the given values read into the table's parser. Empty, or a usage
  /// error's status (the table refused a value CLI11 let through: cannot happen for numbers).
  [[nodiscard]] std::optional<int> read(const App& app) {
    for (std::size_t i = 0; i < N; ++i) {
      if (options_[i] == nullptr || options_[i]->count() == 0) continue;
      const board::options::Option& o = table_[i];
      std::string& w = values_[i];  // texts point into the word: it is kept
      w = o.kind == board::options::Kind::Flag ? std::string(o.name) : std::string(o.name) + "=" + text_[i];
      if (words_.parse_word(w.c_str(), w.size()) != board::options::Error::None) {
        char line[160];
        words_.describe_error(line, sizeof line);
        return app.usage_error(line);
      }
    }
    return std::nullopt;
  }

  const board::options::Words<N>& words() const { return words_; }

 private:
  bool known(const std::string& key) const {
    for (std::size_t i = 0; i < N; ++i)
      if (key == table_[i].name) return true;
    return false;
  }
  bool flag(const std::string& key) const {
    for (std::size_t i = 0; i < N; ++i)
      if (key == table_[i].name) return table_[i].kind == board::options::Kind::Flag;
    return false;
  }

  const board::options::Option (&table_)[N];
  board::options::Words<N> words_;
  std::string text_[N];
  std::string values_[N];
  CLI::Option* options_[N]{};
  std::vector<std::string> args_;
  std::vector<char*> ptrs_;
};

}  // namespace lieact::host::cli

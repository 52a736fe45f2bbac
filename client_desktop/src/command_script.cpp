#include "command_script.h"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include "mhg/control/command_text.h"

namespace mhg::desktop {

std::vector<ScriptEntry> readScript(const std::string& path, const std::string& client) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the command script");
  std::vector<ScriptEntry> entries;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string text = line.substr(0, line.find('#'));
    std::vector<std::string> words = splitWords(text);
    if (words.empty()) continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    ScriptEntry e;
    e.line = number;
    try {
      size_t used = 0;
      const long frame = std::stol(words[0], &used);
      if (used != words[0].size() || frame < 0 || frame > 10000000) throw std::invalid_argument("");
      e.frame = static_cast<int>(frame);
    } catch (const std::exception&) {
      throw std::invalid_argument(where + "expected a frame index, got '" + words[0] + "'");
    }
    words.erase(words.begin());
    try {
      e.command = parseCommand(words, client);
    } catch (const std::invalid_argument& err) {
      throw std::invalid_argument(where + err.what());
    }
    e.text = text.substr(text.find(words.front()));
    while (!e.text.empty() && std::isspace(static_cast<unsigned char>(e.text.back()))) e.text.pop_back();
    entries.push_back(std::move(e));
  }
  std::stable_sort(entries.begin(), entries.end(), [](const ScriptEntry& a, const ScriptEntry& b) { return a.frame < b.frame; });
  return entries;
}

}  // namespace mhg::desktop

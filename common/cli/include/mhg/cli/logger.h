#pragma once
// Where a library reports what it did, line by line: the tools pass spdlog or stderr, tests
// collect the lines. An empty Logger reports nothing.
#include <functional>
#include <string>

namespace mhg {

using Logger = std::function<void(const std::string&)>;

}  // namespace mhg

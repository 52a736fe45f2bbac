add_executable(mhg-synth main.cpp)
target_link_libraries(mhg-synth PRIVATE mhg::cli mhg::synth mhg::dataset mhg::bundle mhg::splat CLI11::CLI11 nlohmann_json::nlohmann_json)

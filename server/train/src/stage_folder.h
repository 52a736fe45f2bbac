#pragma once
// What every hierarchy stage does with its folder OUT/<stage>: model.json, written last, marks
// it finished; a finished stage is kept (--resume), redone (--overwrite) or refused.
#include <filesystem>
#include <string>

#include "mhg/train/hierarchy_stages.h"
#include "staged_files.h"

namespace mhg::train {

inline constexpr const char* kStageManifest = "model.json";
// An interrupted stage's place: its bundle so far sits beside it, without the manifest.
inline constexpr const char* kProgress = "progress.json";

// The integer `key` of `folder`'s progress.json; -1 without the file. Throws FormatError
// naming the file when it is broken or lacks the key.
int readProgress(const std::filesystem::path& folder, const std::string& key);
// The times the hierarchy stages sample the deformation at: max(init_times, training views),
// K_0 of paper Sec. 3.2.
int hierarchyTimes(const HierarchyOptions& options);

// Refuses a finished stage unless told what to do with it; true when --resume keeps it.
bool keepFinished(const HierarchyOptions& options, const std::filesystem::path& folder);
// Makes `folder` ready for a new bundle: created, stale staged files and the manifest gone (the
// stage is unfinished until its new manifest is written).
void openStageFolder(const std::filesystem::path& folder);
// Stages `text` as `name`. Throws FormatError when it cannot be written.
void writeText(StagedFiles& files, const std::string& name, const std::string& text);
// The number of training views of the D-NeRF dataset at `data`.
size_t trainingViews(const std::string& data);
// Whether the stages take parts from the dataset's masks: use_masks is on and DATA/masks/train
// exists.
bool usesMasks(const HierarchyOptions& options);

}  // namespace mhg::train

#pragma once

// The memory budget for voxels (DESIGN.md "Volumes larger than memory"): a
// volume beyond it is backed by a scratch file in the cache folder instead
// of RAM. The scene's memory_budget_mib wins, then the setting
// memory/budgetMiB, then what leaves the machine a quarter of its RAM free.

#include <optional>

namespace fovea {

// Sets the process's VoxelStoragePolicy before a volume is loaded; returns
// the budget in bytes. Scratch files go to <cache>/voxels, the volume cache
// to <cache>/volumes, both made if missing.
long long applyMemoryBudget(std::optional<double> sceneMiB);

} // namespace fovea

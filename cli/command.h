#pragma once
// The subcommand table of the plavis executable (STYLE.md 11): each module's commands are
// added by one function; each command only parses its options and calls a typed library
// function, so that tests can call the same function directly.

#include <CLI/CLI.hpp>

namespace plavis::cli {

/// `plavis analyze ...`: statistics of confusion matrices and response logs.
void AddAnalyzeCommands(CLI::App& app);

/// `plavis speaker ...`: the embedded virtual speaker and its recording studio.
void AddSpeakerCommands(CLI::App& app);

/// `plavis model ...`: building and looking at a speaker's shape model.
void AddModelCommands(CLI::App& app);

/// `plavis appearance build`: the appearance models of a look (tracker/appearance).
void AddAppearanceCommands(CLI::App& app);

/// `plavis stimuli build|design` and `plavis render`: stimulus sets and trajectory videos.
void AddStimuliCommands(CLI::App& app);

/// `plavis speaker record`: an utterance of the virtual speaker (added to `speaker`).
void AddSpeakerRecordCommand(CLI::App& speaker);

/// `plavis track`: 3D face movements from a video (tracker/track).
void AddTrackCommand(CLI::App& app);

/// `plavis evaluate`: tracked trajectories against a ground truth (tracker/eval).
void AddEvaluateCommand(CLI::App& app);

/// `plavis tracking study`: thesis chapter 4 on the virtual speaker (corpora/study).
void AddTrackingCommands(CLI::App& app);

/// `plavis serve`, `plavis export`, `plavis experiment init`: the experiment runner.
void AddExperimentCommands(CLI::App& app);

/// `plavis simulate`: virtual participants through a running `plavis serve`.
void AddSimulateCommand(CLI::App& app);

/// The environment variables that choose how the suite runs, read once here and passed to the
/// libraries: PLAVIS_GL ("osmesa" or "egl": the offscreen OpenGL of every renderer). Throws
/// InputError naming a variable whose value is not one of its choices.
void ApplyEnvironment();

}  // namespace plavis::cli

// `pmf faces learn|list|rename|forget|auto-learn`: the face gallery of a
// running pmf-server (LearnFace, ListFaces, RenameFace, ForgetFace, SetAutoLearn).
#pragma once

namespace pmf::client {

// argv as main() got it, argv[1] == "faces". Returns the process exit code.
int RunFacesCommand(int argc, char** argv);

}  // namespace pmf::client

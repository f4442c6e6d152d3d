// Mesh obstacles' files: OBJ and STL read through Assimp (Debian's libassimp-dev) into a MeshDef. A build
// without Assimp (the browser's) refuses them with a message saying so.
#pragma once
#include <stdexcept>
#include <string>

#include "simulation_def.h"

namespace rivulet {

/// A mesh file that cannot be read; the message says what is wrong (the caller adds the file and key).
class MeshFileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// True when this build reads mesh files.
bool mesh_files_supported();

/// The triangles of the OBJ or STL file at `path`, corners at the same position merged into one vertex
/// (STL repeats them per triangle), in the file's coordinates. Throws MeshFileError.
MeshDef read_mesh_file(const std::string& path);

}  // namespace rivulet

// The paths of --set and of animation keys: "film.width", "objects[1].radius",
// "lights[0].position[2]". Keys are separated by dots, list entries indexed in brackets.
#pragma once
#include <string>

#include "core/params/params.h"

namespace lancer {

// Sets the value at `path`: list entries must exist; object keys are created. Errors:
// Error(where + ": " + problem), e.g. "--set x[3]=1: x[3] is not an existing list entry".
void setJsonPath(Json& json, const std::string& path, Json value, const std::string& where);

}  // namespace lancer

#pragma once
// One form for every error in an XML file the project reads (URDF robots): the file, the line
// and the element, so the message points at what to fix. The master's joint-list reader and the
// worker's full URDF parser both use it, so a robot refused by either reads the same.
#include <string>

#include "common/status.h"

namespace tinyxml2 {
class XMLElement;
}

namespace simloid {

// "ORIGIN:LINE: <tag name="x">: WHAT", or "ORIGIN: WHAT" without an element.
Error XmlErrorAt(const std::string& origin, const tinyxml2::XMLElement* element,
                 const std::string& what);

}  // namespace simloid

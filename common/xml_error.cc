#include "common/xml_error.h"

#include <sstream>

#include <tinyxml2.h>

namespace simloid {

Error XmlErrorAt(const std::string& origin, const tinyxml2::XMLElement* element,
                 const std::string& what) {
  std::ostringstream s;
  s << origin;
  if (element) {
    s << ":" << element->GetLineNum() << ": <" << element->Name();
    if (const char* n = element->Attribute("name")) s << " name=\"" << n << "\"";
    s << ">";
  }
  s << ": " << what;
  return MakeError(s.str());
}

}  // namespace simloid

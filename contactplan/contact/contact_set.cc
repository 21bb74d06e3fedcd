#include "contactplan/contact/contact_set.h"

namespace contactplan::contact {

const char* PairCategoryName(PairCategory category) {
  switch (category) {
    case PairCategory::kObjectEnvironment:
      return "object-environment";
    case PairCategory::kObjectRobot:
      return "object-robot";
    case PairCategory::kObjectObject:
      return "object-object";
    case PairCategory::kRobotEnvironment:
      return "robot-environment";
  }
  return "unknown";
}

Contact& ContactSet::Append() {
  if (static_cast<size_t>(size_) == contacts_.size()) contacts_.emplace_back();
  return contacts_[static_cast<size_t>(size_++)];
}

}  // namespace contactplan::contact

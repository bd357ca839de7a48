// Where the services announce what happened (a mission's step, a job's progress,
// log line or metric): the WebSocket hub implements it. A payload is encoded once
// by the caller and handed to every subscriber of the topic as is.
#pragma once

#include <string>

namespace lakewatch {

class Publisher {
 public:
  virtual ~Publisher() = default;
  // topic: "missions/<id>" or "jobs/<id>"; payload: one JSON text.
  virtual void Publish(const std::string& topic, const std::string& payload) = 0;
};

}  // namespace lakewatch

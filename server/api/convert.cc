#include "server/api/convert.h"

#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/time_util.h"
#include "server/api/auth.h"
#include "server/api/ids.h"

namespace orchard::api {
namespace {

void SetTime(int64_t ms, google::protobuf::Timestamp* t) {
  if (ms > 0) *t = google::protobuf::util::TimeUtil::MillisecondsToTimestamp(ms);
}

}  // namespace

v1::SessionState ToProto(store::SessionState s) {
  switch (s) {
    case store::SessionState::kQueued:
      return v1::SESSION_STATE_QUEUED;
    case store::SessionState::kProcessing:
      return v1::SESSION_STATE_PROCESSING;
    case store::SessionState::kDone:
      return v1::SESSION_STATE_DONE;
    case store::SessionState::kFailed:
      return v1::SESSION_STATE_FAILED;
  }
  return v1::SESSION_STATE_UNSPECIFIED;
}

v1::JobState ToProto(store::JobState s) {
  return static_cast<v1::JobState>(static_cast<int>(s) + 1);
}
store::JobState FromProto(v1::JobState s) {
  return static_cast<store::JobState>(static_cast<int>(s) - 1);
}
v1::JobKind ToProto(store::JobKind k) { return static_cast<v1::JobKind>(static_cast<int>(k) + 1); }

v1::Orchard ToProto(const store::OrchardRecord& o) {
  v1::Orchard out;
  out.set_name(o.name);
  SetTime(o.create_time_ms, out.mutable_create_time());
  out.set_session_count(o.session_count);
  out.set_tree_count(o.tree_count);
  return out;
}

v1::Upload ToProto(const store::UploadRecord& u) {
  v1::Upload out;
  out.set_name(UploadName(u.id));
  out.set_orchard(u.orchard);
  out.set_file_name(u.file_name);
  out.set_size_bytes(u.size_bytes);
  out.set_sha256(u.sha256);
  out.set_committed_size(u.committed_size);
  out.set_complete(u.complete);
  if (u.bag_id) out.set_bag_id(FormatId('B', *u.bag_id));
  return out;
}

v1::Session ToProto(const store::SessionRecord& s) {
  v1::Session out;
  out.set_id(FormatId('S', s.id));
  out.set_orchard(s.orchard);
  out.set_date(s.date);
  out.set_row(s.row);
  out.set_state(ToProto(s.state));
  for (const store::BagRecord& b : s.bags) {
    v1::Bag* bag = out.add_bags();
    bag->set_id(FormatId('B', b.id));
    bag->set_sha256(b.sha256);
    bag->set_size_bytes(b.size_bytes);
    bag->set_file_name(b.file_name);
  }
  out.set_fruit_count(static_cast<int32_t>(s.fruit_count));
  if (s.latest_job_id) out.set_job(FormatId('J', s.latest_job_id));
  SetTime(s.create_time_ms, out.mutable_create_time());
  if (const auto& g = s.georeference) {
    v1::Georeference* p = out.mutable_georeference();
    p->set_origin_lat(g->origin_lat);
    p->set_origin_lon(g->origin_lon);
    p->set_origin_alt_m(g->origin_alt_m);
    p->set_yaw_rad(g->yaw_rad);
    p->set_east_m(g->east_m);
    p->set_north_m(g->north_m);
    p->set_up_m(g->up_m);
    p->set_rms_m(g->rms_m);
    p->set_fixes(static_cast<int32_t>(g->fixes));
    p->set_inliers(static_cast<int32_t>(g->inliers));
  }
  return out;
}

v1::Job ToProto(const store::JobRecord& j) {
  v1::Job out;
  out.set_id(FormatId('J', j.id));
  out.set_kind(ToProto(j.kind));
  out.set_state(ToProto(j.state));
  out.set_orchard(j.orchard);
  if (j.session_id) out.set_session(FormatId('S', *j.session_id));
  out.mutable_progress()->set_stage(j.stage);
  out.mutable_progress()->set_fraction(j.fraction);
  out.mutable_progress()->set_message(j.message);
  if (j.error_code != 0) {
    out.mutable_error()->set_code(j.error_code);
    out.mutable_error()->set_message(j.error_message);
  }
  if (j.state == store::JobState::kSucceeded && !j.result_json.empty()) {
    (void)google::protobuf::util::JsonStringToMessage(j.result_json, out.mutable_result());
  }
  SetTime(j.create_time_ms, out.mutable_create_time());
  SetTime(j.start_time_ms, out.mutable_start_time());
  SetTime(j.end_time_ms, out.mutable_end_time());
  out.set_attempts(j.attempts);
  out.set_cancel_requested(j.cancel_requested);
  if (!j.params_json.empty() && j.params_json != "{}") {
    (void)google::protobuf::util::JsonStringToMessage(j.params_json, out.mutable_parameters());
  }
  return out;
}

v1::Fruit ToProto(const store::FruitRecord& f) {
  v1::Fruit out;
  out.set_id(FormatId('F', f.id));
  out.set_session(FormatId('S', f.session_id));
  out.add_position(f.x);
  out.add_position(f.y);
  out.add_position(f.z);
  out.set_diameter_m(f.diameter_m.value_or(0));
  out.set_diameter_sigma_m(f.diameter_sigma_m.value_or(0));
  out.set_tree(f.tree);
  out.set_observations(f.observation_count);
  if (f.identity_id) out.set_identity(FormatId('I', *f.identity_id));
  return out;
}

v1::Token ToProto(const store::TokenRecord& t) {
  v1::Token out;
  out.set_id(FormatId('T', t.id));
  out.set_name(t.name);
  out.set_role(ToProto(t.role));
  out.set_orchard(t.orchard);
  SetTime(t.create_time_ms, out.mutable_create_time());
  return out;
}

v1::Tree ToProto(const store::TreeRecord& t) {
  v1::Tree out;
  out.set_id(t.name);
  out.set_row(t.row);
  if (t.x && t.y) {
    out.add_position(*t.x);
    out.add_position(*t.y);
    if (t.z) out.add_position(*t.z);
  }
  if (t.lat && t.lon) {
    out.set_lat(*t.lat);
    out.set_lon(*t.lon);
    out.set_has_latlon(true);
  }
  out.set_source(t.source);
  return out;
}

}  // namespace orchard::api

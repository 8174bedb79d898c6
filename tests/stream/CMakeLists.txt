# A camera stream on hand-built people: observations, social cues over a
# track (zones, waving, attention), DescribePerson's sentences and
# FindPeople's matching, the stream and the registry of streams. No models.
pmf_add_test(NAME stream_test
  SRCS observation_test.cc social_events_test.cc person_queries_test.cc stream_test.cc
  DEPS pmf::stream
  LABELS unit)

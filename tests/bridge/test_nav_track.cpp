// auv-nav's track reader: a run's timeseries.csv and a recorded topics/vehicle_state.csv, by column
// name; refusals name the file and the line.
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include "replay_file.hpp"

using auv::nav::parse_track;
using Catch::Matchers::Contains;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_track(text, "track.csv");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  FAIL("accepted:\n" << text);
  return "";
}

const std::string kStateHeader = "vehicle_id,seq,stamp_ns,t,x,y,z,phi,theta,psi,u,v,w,p,q,r\n";

}  // namespace

TEST_CASE("nav track: a recorded vehicle_state.csv, columns by name") {
  const auto rows = parse_track(kStateHeader + "1,1,5,0,1,2,3,0.1,0.2,0.3,4,5,6,0.4,0.5,0.6\n"
                                               "1,2,6,0.01,1.5,2,3,0.1,0.2,0.3,4,5,6,0.4,0.5,0.7\n",
                                "track.csv");
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].t == 0.0);
  CHECK(rows[0].eta[0] == 1.0);
  CHECK(rows[0].eta[5] == 0.3);
  CHECK(rows[0].nu[0] == 4.0);
  CHECK(rows[1].t == 0.01);
  CHECK(rows[1].eta[0] == 1.5);
  CHECK(rows[1].nu[5] == 0.7);
}

TEST_CASE("nav track: a run's timeseries.csv (other columns between and after)") {
  const std::string h = "t,x,y,z,phi,theta,psi,xd,yd,zd,phid,thetad,psid,u,v,w,p,q,r,cmd1\n";
  const auto rows = parse_track(h + "0,1,2,3,4,5,6,9,9,9,9,9,9,7,8,9,10,11,12,99\n", "track.csv");
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].eta[5] == 6.0);
  CHECK(rows[0].nu[0] == 7.0);
  CHECK(rows[0].nu[5] == 12.0);
}

TEST_CASE("nav track: refusals name the file, the line and the reason") {
  CHECK_THAT(error_of(""), Contains("track.csv:1") && Contains("empty"));
  CHECK_THAT(error_of("t,x,y,z,phi,theta,psi,u,v,w,p,q\n0,1,2,3,4,5,6,7,8,9,10,11\n"), Contains("no column 'r'"));
  CHECK_THAT(error_of(kStateHeader), Contains("no rows"));
  CHECK_THAT(error_of(kStateHeader + "1,1,5,0,1,2,3,0.1,0.2,nan,4,5,6,0.4,0.5,0.6\n"),
             Contains("track.csv:2") && Contains("column psi") && Contains("finite"));
  CHECK_THAT(error_of(kStateHeader + "1,1,5,0,1,2,3,0.1,0.2,0.3,4,5,6,0.4,0.5\n"), Contains("15 cells"));
  CHECK_THAT(error_of(kStateHeader + "1,1,5,1,1,2,3,0.1,0.2,0.3,4,5,6,0.4,0.5,0.6\n"
                                     "1,2,5,1,1,2,3,0.1,0.2,0.3,4,5,6,0.4,0.5,0.6\n"),
             Contains("track.csv:3") && Contains("time must rise"));
  CHECK_THAT(error_of(kStateHeader + "1,1,5,0,1,2,x3,0.1,0.2,0.3,4,5,6,0.4,0.5,0.6\n"), Contains("got 'x3'"));
}

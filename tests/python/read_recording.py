"""Read an aris recording with the standard Python MCAP readers only (no aris code).

Prints one JSON object: the run header's seed and stations, the message count per topic,
and decoded values of the first message of chosen topics, which tests/mcap_python.rs
compares with the Rust side.
"""
import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def main(path, station_topic):
    out = {"counts": {}, "samples": {}}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for record in reader.iter_metadata():
            if record.name == "aris.run_header":
                header = json.loads(record.metadata["json"])
                out["seed"] = header["seed"]
                out["stations"] = [s["code"] for s in header["stations"]]
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            topic = channel.topic
            out["counts"][topic] = out["counts"].get(topic, 0) + 1
            if topic == station_topic and message.sequence == 100:
                los = decoded.los[0]
                out["samples"]["station"] = {
                    "seq": decoded.seq,
                    "t_s": decoded.t_s,
                    "pointing": decoded.pointing,
                    "position_gcrs_m": list(decoded.position_gcrs_m),
                    "elevation_rad": los.elevation_rad,
                    "troposphere_dynamic_s": los.delay.troposphere_dynamic_s,
                    "ionosphere_dynamic_tec": los.delay.ionosphere_dynamic_tec,
                    "flags": los.flags,
                }
            if topic == "/correlator/fringes" and message.sequence == 100:
                f0 = decoded.fringes[0]
                out["samples"]["fringe"] = {
                    "n": len(decoded.fringes),
                    "baseline": list(f0.baseline),
                    "source": f0.source,
                    "uvw_m": list(f0.uvw_m),
                    "vis": [[v.re, v.im] for v in f0.vis],
                    "baseline_name": f0.baseline_name,
                    "amplitude": [v.amplitude for v in f0.vis],
                    "phase_rad": [v.phase_rad for v in f0.vis],
                    "stations": list(decoded.stations),
                }
            if topic == "/calibrator/calibrated" and "calibrated" not in out["samples"]:
                if len(decoded.fringes) > 0:
                    c = decoded.fringes[0]
                    out["samples"]["calibrated"] = {
                        "seq": message.sequence,
                        "phase_cal_rad": c.phase_cal_rad,
                        "t_s": c.t_s,
                    }
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

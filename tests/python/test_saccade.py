"""The saccade Python module against the shared real recordings' README facts
and against saccade-cli: arrays are views of the engine's memory, a TTC and a
COCO evaluation equal the CLI's JSON, bad files raise BadInput."""

import json
import os
import subprocess

import numpy as np
import pytest

import saccade

SHARED = os.environ.get("SACCADE_SHARED_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))
REAL = os.path.join(SHARED, "data", "real")
CLI = os.environ.get("SACCADE_CLI", "saccade-cli")


def real(name):
    return os.path.join(REAL, name)


def test_evt3_sample_decodes_to_its_readme_facts(tmp_path):
    rec = saccade.open(real("evt3_sample.raw"), cache_dir=str(tmp_path))
    ev = rec.events()
    assert ev.dtype == saccade.event_dtype and ev.dtype.itemsize == 16
    assert len(ev) == 219596 == rec.info["events"]
    assert (int(ev["t"][0]), int(ev["t"][-1])) == (11718656, 11772513)
    assert int(ev["x"].sum(dtype=np.int64)) == 159113225
    assert int(ev["y"].sum(dtype=np.int64)) == 85638051
    assert int((ev["p"] > 0).sum()) == 115532
    assert (rec.info["width"], rec.info["height"]) == (1280, 720)
    # Event for event as expelliarmus decoded them (the .npy beside it).
    ref = saccade.open(real("evt3_sample.npy"), cache=False).events()
    assert np.array_equal(ev["t"], ref["t"]) and np.array_equal(ev["x"], ref["x"]) and np.array_equal(ev["p"], ref["p"])


def test_other_real_recordings_decode_to_their_facts():
    rec = saccade.open(real("evt2_sample.raw"), cache=False)
    ev = rec.events()
    assert len(ev) == 539481
    assert int(ev["x"].sum(dtype=np.int64)) == 171811022 and int(ev["y"].sum(dtype=np.int64)) == 110162026
    assert int((ev["p"] > 0).sum()) == 367855
    ncars = saccade.open(real("sample_ncars.dat"), cache=False).events()
    assert len(ncars) == 2009 and int(ncars["x"].max()) == 77 and int((ncars["p"] > 0).sum()) == 1350
    blink = saccade.open(real("dvs128_blink/calibration_1.aedat"), cache=False).events()
    assert len(blink) == 182988 and (int(blink["t"][0]), int(blink["t"][-1])) == (153751326, 154314228)
    dv = saccade.open(real("sample.aedat4"), cache=False)
    assert len(dv.events()) > 0 and len(dv.imu) > 0 and dv.imu.dtype.names == ("t", "gyro", "accel", "temperature")


def test_arrays_are_read_only_views_of_the_mapped_cache(tmp_path):
    rec = saccade.open(real("evt3_sample.raw"), cache_dir=str(tmp_path))
    rec = saccade.open(real("evt3_sample.raw"), cache_dir=str(tmp_path))  # now mapped from the cache
    assert rec.mapped
    ev = rec.events()
    assert ev.__array_interface__["data"][0] == rec._events_address()
    assert ev.base is not None and not ev.flags.writeable and not ev.flags.owndata
    part = rec.events(t0_us=11_730_000, t1_us=11_740_000)
    assert part.__array_interface__["data"][0] == rec._events_address() + 16 * int(np.searchsorted(ev["t"], 11_730_000))
    assert part["t"].min() >= 11_730_000 and part["t"].max() < 11_740_000
    # The array keeps the recording alive.
    del rec
    assert int(part["t"][0]) >= 11_730_000
    t, rate = saccade.open(real("evt3_sample.raw"), cache_dir=str(tmp_path)).event_rate(10000)
    assert len(t) == len(rate) and abs(rate.sum() * 0.01 - 219596) < 1


def test_written_files_read_back(tmp_path):
    ev = saccade.open(real("evt2_sample.raw"), cache=False).events(t1_us=1_330_000)
    for ext in (".csv", ".h5", ".raw"):
        out = tmp_path / ("w" + ext)
        saccade.write(out, ev, 640, 480)
        back = saccade.open(out, cache=False).events()
        assert np.array_equal(back["t"], ev["t"]) and np.array_equal(back["x"], ev["x"]) and np.array_equal(back["p"], ev["p"])
    with pytest.raises(saccade.InvalidArgument):
        saccade.write(tmp_path / "bad.csv", ev, 10, 10)


def test_ttc_equals_the_cli_json(tmp_path):
    path = real("evt3_sample.raw")
    mine = saccade.ttc(saccade.open(path, cache_dir=str(tmp_path)), method="ettc", single=True)
    out = subprocess.run([CLI, "ttc", path, "--json", "--method", "ettc", "--single"], check=True,
                         capture_output=True, text=True, env=dict(os.environ, SACCADE_CACHE_DIR=str(tmp_path))).stdout
    theirs = json.loads(out)
    for k in ("a", "box", "ttc_s", "valid", "n_events", "t_us", "method"):
        assert mine[k] == theirs[k], k


def test_ttc_of_an_events_array_equals_that_of_its_file():
    rec = saccade.open(real("evt3_sample.raw"), cache=False)
    from_array = saccade.ttc(rec.events(), method="ettc", single=True, width=1280, height=720)
    from_file = saccade.ttc(rec, method="ettc", single=True)
    assert from_array["ttc_s"] == from_file["ttc_s"] and from_array["n_events"] == from_file["n_events"]
    with pytest.raises(saccade.InvalidArgument):
        saccade.ttc(rec.events(), single=True)


def test_ttc_over_a_range_gives_its_estimates_as_an_array():
    r = saccade.ttc(real("evt2_sample.raw"), method="ettc", box=(0, 0, 640, 480), window_us=10000)
    table = r["estimates_table"]
    assert len(table) == r["estimates"] > 0
    assert table.dtype.names[:2] == ("t_us", "ttc_s")
    assert int(table["valid"].sum()) == r["valid"]


def test_coco_evaluation_equals_the_cli(tmp_path):
    gt = tmp_path / "gt.csv"
    dt = tmp_path / "dt.csv"
    gt.write_text("t_us,track_id,class,x,y,w,h,score\n0,1,car,10,10,20,20,1\n0,2,car,50,50,10,10,1\n1000,1,car,12,10,20,20,1\n")
    dt.write_text("t_us,track_id,class,x,y,w,h,score\n0,-1,car,11,10,20,20,0.9\n0,-1,car,80,80,10,10,0.4\n1000,-1,car,12,11,20,20,0.8\n")
    mine = saccade.eval_coco(gt, dt, iou="0.5:0.05:0.95")
    out = subprocess.run([CLI, "eval", "coco", "--gt", str(gt), "--dt", str(dt), "--iou", "0.5:0.05:0.95", "--json"],
                         check=True, capture_output=True, text=True).stdout
    assert mine == json.loads(out)


def test_bad_files_raise_bad_input(tmp_path):
    bad = tmp_path / "cut.raw"
    bad.write_bytes(b"% evt 3.0\n% end\n" + bytes([0xFF] * 7))
    with pytest.raises(saccade.BadInput) as e:
        saccade.open(bad, cache=False)
    assert "byte 22" in str(e.value)
    with pytest.raises(saccade.NotFound):
        saccade.open(tmp_path / "missing.raw")
    with pytest.raises(saccade.InvalidArgument):
        saccade.open(real("evt2_sample.raw"), no_such_option=1)
    assert issubclass(saccade.BadInput, saccade.Error)
    with pytest.raises(saccade.BadInput):
        saccade.ttc(bad, single=True)


def test_representations_of_a_window():
    rec = saccade.open(real("evt3_sample.raw"), cache=False)
    win = rec.slice(11_730_000, 11_740_000)
    count = saccade.representations.count(win, 1280, 720)
    assert count.shape == (720, 1280) and count.dtype == np.float32 and int(count.sum()) == len(win)
    assert count[int(win["y"][0]), int(win["x"][0])] >= 1
    img = saccade.representations.polarity_image(win, 1280, 720)
    assert img.shape == (720, 1280, 3) and img.dtype == np.uint8
    ts = saccade.representations.time_surface(win, 1280, 720, t_ref_us=11_740_000, tau_us=50_000)
    assert 0 < ts.max() <= 1
    assert saccade.representations.mreq(win, 1280, 720).shape[:2] == (720, 1280)
    # The IWE: unwarped (a = 0) it holds every event once; the TTC estimate's motion sharpens it.
    est = saccade.ttc(rec, method="ettc", single=True)
    flat = saccade.representations.iwe(win, 1280, 720)
    warped = saccade.representations.iwe(win, 1280, 720, a=est["a"])
    assert flat.shape == (720, 1280) and abs(float(flat.sum()) - len(win)) < 0.01 * len(win)
    assert warped.var() > 0
    # Any structured array with t, x, y, p works, not only Saccade's own layout.
    mine = np.zeros(3, dtype=[("t", "i8"), ("x", "i4"), ("y", "i4"), ("p", "i4")])
    mine["x"] = [1, 2, 3]
    assert saccade.representations.count(mine, 4, 4).sum() == 3
    with pytest.raises(saccade.InvalidArgument):
        saccade.representations.count(mine, 2, 2)


def test_annotations_round_trip_through_formats(tmp_path):
    src = tmp_path / "boxes.csv"
    src.write_text("t_us,track_id,class,x,y,w,h,score\n0,1,car,10,10,20,20,1\n1000,1,car,12,10,20,20,1\n"
                   "0,2,person,50,50,10,10,1\n")
    a = saccade.Annotations.load(src)
    assert a.labels == ["car", "person"] and len(a) == 2
    assert list(a.boxes())[1] == (1, "car", "event", 1000, 12.0, 10.0, 20.0, 20.0, False)
    assert a.save(tmp_path / "a.json") == []
    assert saccade.Annotations.load(tmp_path / "a.json").document == a.document
    lost = a.save(tmp_path / "a_coco.json", format="coco", width=640, height=480)
    assert isinstance(lost, list)
    with pytest.raises(saccade.InvalidArgument):
        a.save(tmp_path / "x", format="nope")


def test_open_reports_progress_and_a_false_answer_cancels(tmp_path):
    big = tmp_path / "big.csv"
    ev = saccade.open(real("evt2_sample.raw"), cache=False).events()
    saccade.write(big, ev, 640, 480)
    seen = []
    rec = saccade.open(big, cache=False, progress=lambda f, stage: seen.append(f))
    assert len(rec.events()) == len(ev) and seen and 0 <= seen[0] <= 1
    with pytest.raises(saccade.Error):
        saccade.open(big, cache=False, progress=lambda f, stage: False)

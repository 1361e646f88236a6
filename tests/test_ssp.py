"""SSP: a system made elsewhere (.ssp) runs through `astrobaby run`."""

import csv
import math
import zipfile

import pytest

from astrobaby.cosim.cli import main

SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="chain">
  <ssd:System name="root">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="system"><ssv:Parameters>
        <ssv:Parameter name="two.x0"><ssv:Real value="0.5"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="one" source="resources/ode.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="one"><ssv:Parameters>
            <ssv:Parameter name="a"><ssv:Real value="2.0"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="two" source="resources/ode3.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="one" startConnector="y" endElement="two" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"""


@pytest.fixture
def ssp(build_fmu, tmp_path):
    path = tmp_path / "chain.ssp"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", SSD)
        z.write(build_fmu("ode", 2), "resources/ode.fmu")
        z.write(build_fmu("ode", 3), "resources/ode3.fmu")
    return path


def test_an_ssp_runs_with_its_parameters_and_connections(ssp, tmp_path):
    out = tmp_path / "out"
    assert main(["run", str(ssp), "-o", str(out), "--step-size", "0.001", "--no-progress"]) == 0
    with open(out / "signals.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert float(rows[0]["two.x"]) == 0.5  # system-level binding two.x0
    last = rows[-1]
    assert float(last["time"]) == pytest.approx(2.0)  # DefaultExperiment stopTime
    assert float(last["one.x"]) == pytest.approx(math.exp(-4.0), rel=1e-9)  # component binding a = 2
    exact = 1.5 * math.exp(-2.0) - math.exp(-4.0)  # x' = -x + e^{-2t}, x(0) = 0.5
    assert float(last["two.x"]) == pytest.approx(exact, rel=2e-3)


def test_a_broken_ssp_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.ssp"
    bad.write_text("not a zip")
    assert main(["run", str(bad), "-o", str(tmp_path / "o")]) == 2
    assert f"SSP {bad}: not an SSP (not a zip file)" in capsys.readouterr().err
    nossd = tmp_path / "empty.ssp"
    with zipfile.ZipFile(nossd, "w") as z:
        z.writestr("readme.txt", "")
    assert main(["run", str(nossd), "-o", str(tmp_path / "o")]) == 2
    assert f"SSP {nossd}: invalid SystemStructure.ssd" in capsys.readouterr().err


def test_validate_checks_an_ssp_without_running_it(ssp, tmp_path, capsys):
    assert main(["validate", str(ssp)]) == 0
    assert capsys.readouterr().out.startswith(f"{ssp}: ok (2 components, ")
    bad = tmp_path / "bad.ssp"
    bad.write_text("not a zip")
    assert main(["validate", str(bad)]) == 2
    assert f"SSP {bad}: not an SSP (not a zip file)" in capsys.readouterr().err

<?xml version="1.0"?>
<!-- alpha69 test aircraft (a normalised elevator): a linear lift curve with a stall, a conventional tail,
     tests/test_jsbsim.py and tests/test_fleet.py; the seven test aircraft share one template. -->
<fdm_config name="normelev" version="2.0" release="ALPHA">
  <metrics>
    <wingarea unit="FT2">200</wingarea>
    <wingspan unit="FT">30</wingspan>
    <chord unit="FT">7</chord>
    <location name="AERORP" unit="IN"><x>0</x><y>0</y><z>0</z></location>
    <location name="EYEPOINT" unit="IN"><x>0</x><y>0</y><z>0</z></location>
    <location name="VRP" unit="IN"><x>0</x><y>0</y><z>0</z></location>
  </metrics>
  <mass_balance>
    <ixx unit="SLUG*FT2">5000</ixx>
    <iyy unit="SLUG*FT2">15000</iyy>
    <izz unit="SLUG*FT2">19000</izz>
    <emptywt unit="LBS">8000</emptywt>
    <location name="CG" unit="IN"><x>0</x><y>0</y><z>0</z></location>
  </mass_balance>
  <ground_reactions/>
  <propulsion>
    <engine file="J85-GE-5">
      <location unit="IN"><x>0</x><y>0</y><z>0</z></location>
      <orient unit="DEG"><pitch>0</pitch><roll>0</roll><yaw>0</yaw></orient>
      <feed>0</feed>
      <thruster file="direct">
        <location unit="IN"><x>0</x><y>0</y><z>0</z></location>
        <orient unit="DEG"><pitch>0</pitch><roll>0</roll><yaw>0</yaw></orient>
      </thruster>
    </engine>
    <tank type="FUEL">
      <location unit="IN"><x>0</x><y>0</y><z>0</z></location>
      <capacity unit="LBS">200</capacity>
      <contents unit="LBS">100</contents>
    </tank>
  </propulsion>
  <flight_control name="FCS: normelev">
    <channel name="Pitch">
      <summer name="fcs/pitch-sum">
        <input>fcs/elevator-cmd-norm</input>
        <input>fcs/pitch-trim-cmd-norm</input>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/elevator-pos-norm</output>
      </summer>
      <aerosurface_scale name="fcs/elevator-angle">
        <input>fcs/elevator-pos-norm</input>
        <range><min>-0.35</min><max>0.35</max></range>
        <output>fcs/elevator-pos-rad</output>
      </aerosurface_scale>
    </channel>
    <channel name="Roll">
      <aerosurface_scale name="fcs/aileron-control">
        <input>fcs/aileron-cmd-norm</input>
        <range><min>-0.35</min><max>0.35</max></range>
        <output>fcs/left-aileron-pos-rad</output>
      </aerosurface_scale>
    </channel>
    <channel name="Yaw">
      <aerosurface_scale name="fcs/rudder-control">
        <input>fcs/rudder-cmd-norm</input>
        <range><min>-0.35</min><max>0.35</max></range>
        <output>fcs/rudder-pos-rad</output>
      </aerosurface_scale>
    </channel>
  </flight_control>
  <aerodynamics>
    <axis name="LIFT">
      <function name="aero/coefficient/CLalpha">
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar>aero/alpha-rad</independentVar>
            <tableData>
          -0.350 -1.4750
          -0.200 -0.8000
          0.000 0.1000
          0.280 1.3600
          0.380 1.1600
          0.600 0.7200
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/coefficient/CLde">
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>fcs/elevator-pos-norm</property>
          <value>0.1400</value>
        </product>
      </function>
    </axis>
    <axis name="DRAG">
      <function name="aero/coefficient/CD">
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <sum>
            <value>0.02</value>
            <product><value>0.8</value><property>aero/alpha-rad</property><property>aero/alpha-rad</property></product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="SIDE">
      <function name="aero/coefficient/CYb">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>aero/beta-rad</property><value>-0.8</value></product>
      </function>
    </axis>
    <axis name="ROLL">
      <function name="aero/coefficient/Clb">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property><property>aero/beta-rad</property><value>-0.08</value></product>
      </function>
      <function name="aero/coefficient/Clp">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property><property>aero/bi2vel</property>
          <property>velocities/p-aero-rad_sec</property><value>-0.4</value></product>
      </function>
      <function name="aero/coefficient/Clda">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property><property>fcs/left-aileron-pos-rad</property><value>0.1</value></product>
      </function>
    </axis>
    <axis name="PITCH">
      <function name="aero/coefficient/Cm">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <sum><value>0.03</value><product><value>-0.8</value><property>aero/alpha-rad</property></product></sum>
        </product>
      </function>
      <function name="aero/coefficient/Cmq">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property><property>aero/ci2vel</property>
          <property>velocities/q-aero-rad_sec</property><value>-15.0</value></product>
      </function>
      <function name="aero/coefficient/Cmde">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property><property>fcs/elevator-pos-norm</property>
          <value>-0.4200</value></product>
      </function>
    </axis>
    <axis name="YAW">
      <function name="aero/coefficient/Cnb">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property><property>aero/beta-rad</property><value>0.1</value></product>
      </function>
      <function name="aero/coefficient/Cnr">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property><property>aero/bi2vel</property>
          <property>velocities/r-aero-rad_sec</property><value>-0.15</value></product>
      </function>
      <function name="aero/coefficient/Cndr">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property><property>fcs/rudder-pos-rad</property><value>-0.08</value></product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>

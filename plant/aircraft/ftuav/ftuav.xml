<?xml version="1.0"?>
<!-- GENERATED from plant/aircraft_data.py (python -m plant.aircraft_data with the write flag). Do not edit. -->
<fdm_config name="ftuav" version="2.0" release="BETA">
  <fileheader>
    <author>ftdt project</author>
    <description>FT-UAV: Navion-derived fixed-wing UAV for fault-tolerant control research</description>
    <reference refID="Nelson1998" author="R. C. Nelson" title="Flight Stability and Automatic Control, 2nd ed., App. B" date="1998"/>
    <reference refID="Roskam" author="J. Roskam" title="Airplane Flight Dynamics and Automatic Flight Controls, Part I, App. B" date="1995"/>
    <reference refID="BeardMcLain" author="R. W. Beard, T. W. McLain" title="Small Unmanned Aircraft, eq. 4.9" date="2012"/>
  </fileheader>

  <metrics>
    <wingarea unit="FT2">184.0</wingarea>
    <wingspan unit="FT">33.4</wingspan>
    <chord unit="FT">5.7</chord>
    <htailarea unit="FT2">43.0</htailarea>
    <htailarm unit="FT">16.0</htailarm>
    <vtailarea unit="FT2">12.5</vtailarea>
    <vtailarm unit="FT">16.0</vtailarm>
    <location name="AERORP" unit="IN"><x>100.0</x><y>0.0</y><z>0.0</z></location>
    <location name="EYEPOINT" unit="IN"><x>60</x><y>0</y><z>20</z></location>
    <location name="VRP" unit="IN"><x>0</x><y>0</y><z>0</z></location>
  </metrics>

  <mass_balance>
    <ixx unit="SLUG*FT2">1048.0</ixx>
    <iyy unit="SLUG*FT2">3000.0</iyy>
    <izz unit="SLUG*FT2">3530.0</izz>
    <ixz unit="SLUG*FT2">0.0</ixz>
    <emptywt unit="LBS">1650</emptywt>
    <location name="CG" unit="IN"><x>100.0</x><y>0.0</y><z>0.0</z></location>
    <pointmass name="ballast">
      <weight unit="LBS">1100</weight>
      <location name="POINTMASS" unit="IN"><x>100.0</x><y>0.0</y><z>0.0</z></location>
    </pointmass>
  </mass_balance>

  <ground_reactions>
    <contact type="STRUCTURE" name="NOSE">
      <location unit="IN"><x>20</x><y>0</y><z>-40</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.5</dynamic_friction>
      <spring_coeff unit="LBS/FT">20000</spring_coeff><damping_coeff unit="LBS/FT/SEC">2000</damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_MAIN">
      <location unit="IN"><x>110</x><y>-60</y><z>-40</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.5</dynamic_friction>
      <spring_coeff unit="LBS/FT">20000</spring_coeff><damping_coeff unit="LBS/FT/SEC">2000</damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_MAIN">
      <location unit="IN"><x>110</x><y>60</y><z>-40</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.5</dynamic_friction>
      <spring_coeff unit="LBS/FT">20000</spring_coeff><damping_coeff unit="LBS/FT/SEC">2000</damping_coeff>
    </contact>
  </ground_reactions>

  <external_reactions>
    <force name="thrust" frame="BODY" unit="LBS">
      <location unit="IN"><x>100.0</x><y>0.0</y><z>0.0</z></location>
      <direction><x>1</x><y>0</y><z>0</z></direction>
    </force>
  </external_reactions>

  <flight_control name="FCS">
    <property value="-1">fcs/limit/aileron-min-norm</property>
    <property value="1">fcs/limit/aileron-max-norm</property>
    <property value="0">fcs/jam/aileron-active</property>
    <property value="0">fcs/jam/aileron-pos-norm</property>
    <property value="3">fcs/degrade/aileron-rate-limit-norm_s</property>
    <property value="20">fcs/degrade/aileron-lag-rad_s</property>
    <property value="0">fcs/float/aileron-active</property>
    <property value="0">fcs/runaway/aileron-active</property>
    <property value="0">fcs/runaway/aileron-pos-norm</property>
    <property value="-1">fcs/limit/elevator-min-norm</property>
    <property value="1">fcs/limit/elevator-max-norm</property>
    <property value="0">fcs/jam/elevator-active</property>
    <property value="0">fcs/jam/elevator-pos-norm</property>
    <property value="2.4">fcs/degrade/elevator-rate-limit-norm_s</property>
    <property value="20">fcs/degrade/elevator-lag-rad_s</property>
    <property value="0">fcs/float/elevator-active</property>
    <property value="0">fcs/runaway/elevator-active</property>
    <property value="0">fcs/runaway/elevator-pos-norm</property>
    <property value="-1">fcs/limit/rudder-min-norm</property>
    <property value="1">fcs/limit/rudder-max-norm</property>
    <property value="0">fcs/jam/rudder-active</property>
    <property value="0">fcs/jam/rudder-pos-norm</property>
    <property value="2.4">fcs/degrade/rudder-rate-limit-norm_s</property>
    <property value="20">fcs/degrade/rudder-lag-rad_s</property>
    <property value="0">fcs/float/rudder-active</property>
    <property value="0">fcs/runaway/rudder-active</property>
    <property value="0">fcs/runaway/rudder-pos-norm</property>
    <property value="0">fcs/throttle-cmd-norm</property>
    <property value="1">propulsion/thrust-scale</property>
    <channel name="aileron">
      <switch name="fcs/aileron-runaway">
        <default value="fcs/aileron-cmd-norm"/>
        <test value="fcs/runaway/aileron-pos-norm">
          fcs/runaway/aileron-active GT 0.5
        </test>
        <output>fcs/aileron-act-input-norm</output>
      </switch>
      <actuator name="fcs/aileron-actuator">
        <input>fcs/aileron-act-input-norm</input>
        <lag>fcs/degrade/aileron-lag-rad_s</lag>
        <rate_limit>fcs/degrade/aileron-rate-limit-norm_s</rate_limit>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/aileron-act-norm</output>
      </actuator>
      <fcs_function name="fcs/aileron-float">
        <function>
          <product><value>1.432394488</value><product><value>0.75</value><property>velocities/p-aero-rad_sec</property><property>aero/bi2vel</property></product></product>
        </function>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/float/aileron-pos-norm</output>
      </fcs_function>
      <pure_gain name="fcs/aileron-travel">
        <input>fcs/aileron-act-norm</input>
        <gain>1</gain>
        <clipto><min>fcs/limit/aileron-min-norm</min><max>fcs/limit/aileron-max-norm</max></clipto>
        <output>fcs/aileron-lim-norm</output>
      </pure_gain>
      <switch name="fcs/aileron-jam">
        <default value="fcs/aileron-lim-norm"/>
        <test value="fcs/jam/aileron-pos-norm">
          fcs/jam/aileron-active GT 0.5
        </test>
        <test value="fcs/float/aileron-pos-norm">
          fcs/float/aileron-active GT 0.5
        </test>
        <output>fcs/aileron-pos-norm</output>
      </switch>
      <pure_gain name="fcs/aileron-deflection">
        <input>fcs/aileron-pos-norm</input>
        <gain>0.3490658504</gain>
        <output>fcs/aileron-pos-rad</output>
      </pure_gain>
    </channel>
    <channel name="elevator">
      <switch name="fcs/elevator-runaway">
        <default value="fcs/elevator-cmd-norm"/>
        <test value="fcs/runaway/elevator-pos-norm">
          fcs/runaway/elevator-active GT 0.5
        </test>
        <output>fcs/elevator-act-input-norm</output>
      </switch>
      <actuator name="fcs/elevator-actuator">
        <input>fcs/elevator-act-input-norm</input>
        <lag>fcs/degrade/elevator-lag-rad_s</lag>
        <rate_limit>fcs/degrade/elevator-rate-limit-norm_s</rate_limit>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/elevator-act-norm</output>
      </actuator>
      <fcs_function name="fcs/elevator-float">
        <function>
          <product><value>1.14591559</value><product><value>-1</value><property>aero/alpha-rad</property></product></product>
        </function>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/float/elevator-pos-norm</output>
      </fcs_function>
      <pure_gain name="fcs/elevator-travel">
        <input>fcs/elevator-act-norm</input>
        <gain>1</gain>
        <clipto><min>fcs/limit/elevator-min-norm</min><max>fcs/limit/elevator-max-norm</max></clipto>
        <output>fcs/elevator-lim-norm</output>
      </pure_gain>
      <switch name="fcs/elevator-jam">
        <default value="fcs/elevator-lim-norm"/>
        <test value="fcs/jam/elevator-pos-norm">
          fcs/jam/elevator-active GT 0.5
        </test>
        <test value="fcs/float/elevator-pos-norm">
          fcs/float/elevator-active GT 0.5
        </test>
        <output>fcs/elevator-pos-norm</output>
      </switch>
      <pure_gain name="fcs/elevator-deflection">
        <input>fcs/elevator-pos-norm</input>
        <gain>0.436332313</gain>
        <output>fcs/elevator-pos-rad</output>
      </pure_gain>
    </channel>
    <channel name="rudder">
      <switch name="fcs/rudder-runaway">
        <default value="fcs/rudder-cmd-norm"/>
        <test value="fcs/runaway/rudder-pos-norm">
          fcs/runaway/rudder-active GT 0.5
        </test>
        <output>fcs/rudder-act-input-norm</output>
      </switch>
      <actuator name="fcs/rudder-actuator">
        <input>fcs/rudder-act-input-norm</input>
        <lag>fcs/degrade/rudder-lag-rad_s</lag>
        <rate_limit>fcs/degrade/rudder-rate-limit-norm_s</rate_limit>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/rudder-act-norm</output>
      </actuator>
      <fcs_function name="fcs/rudder-float">
        <function>
          <product><value>1.14591559</value><property>aero/beta-rad</property></product>
        </function>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/float/rudder-pos-norm</output>
      </fcs_function>
      <pure_gain name="fcs/rudder-travel">
        <input>fcs/rudder-act-norm</input>
        <gain>1</gain>
        <clipto><min>fcs/limit/rudder-min-norm</min><max>fcs/limit/rudder-max-norm</max></clipto>
        <output>fcs/rudder-lim-norm</output>
      </pure_gain>
      <switch name="fcs/rudder-jam">
        <default value="fcs/rudder-lim-norm"/>
        <test value="fcs/jam/rudder-pos-norm">
          fcs/jam/rudder-active GT 0.5
        </test>
        <test value="fcs/float/rudder-pos-norm">
          fcs/float/rudder-active GT 0.5
        </test>
        <output>fcs/rudder-pos-norm</output>
      </switch>
      <pure_gain name="fcs/rudder-deflection">
        <input>fcs/rudder-pos-norm</input>
        <gain>0.436332313</gain>
        <output>fcs/rudder-pos-rad</output>
      </pure_gain>
    </channel>
    <channel name="throttle">
      <actuator name="fcs/throttle-actuator">
        <input>fcs/throttle-cmd-norm</input>
        <lag>5.0</lag>
        <rate_limit>0.5</rate_limit>
        <clipto><min>0</min><max>1</max></clipto>
        <output>fcs/throttle-pos-norm</output>
      </actuator>
      <fcs_function name="propulsion/thrust-lbs">
        <function>
          <product><property>fcs/throttle-pos-norm</property><property>propulsion/thrust-scale</property><value>1200</value><pow><quotient><property>atmosphere/rho-slugs_ft3</property><value>0.0023769</value></quotient><value>0.75</value></pow></product>
        </function>
        <output>external_reactions/thrust/magnitude</output>
      </fcs_function>
    </channel>
  </flight_control>

  <aerodynamics>
    <property value="1">aero/scale/CL0</property>
    <property value="1">aero/scale/CLalpha</property>
    <property value="1">aero/scale/CLq</property>
    <property value="1">aero/scale/CLadot</property>
    <property value="1">aero/scale/CLde</property>
    <property value="1">aero/scale/CD0</property>
    <property value="1">aero/scale/CDi</property>
    <property value="1">aero/scale/CDmach</property>
    <property value="1">aero/scale/CDbeta</property>
    <property value="1">aero/scale/CDde</property>
    <property value="1">aero/scale/CDgear</property>
    <property value="1">aero/scale/CYb</property>
    <property value="1">aero/scale/CYp</property>
    <property value="1">aero/scale/CYr</property>
    <property value="1">aero/scale/CYdr</property>
    <property value="1">aero/scale/Cl0</property>
    <property value="1">aero/scale/Clb</property>
    <property value="1">aero/scale/Clp</property>
    <property value="1">aero/scale/Clr</property>
    <property value="1">aero/scale/Clda</property>
    <property value="1">aero/scale/Cldr</property>
    <property value="1">aero/scale/Cm0</property>
    <property value="1">aero/scale/Cmalpha</property>
    <property value="1">aero/scale/Cmq</property>
    <property value="1">aero/scale/Cmadot</property>
    <property value="1">aero/scale/Cmde</property>
    <property value="1">aero/scale/Cn0</property>
    <property value="1">aero/scale/Cna</property>
    <property value="1">aero/scale/Cnb</property>
    <property value="1">aero/scale/Cnp</property>
    <property value="1">aero/scale/Cnr</property>
    <property value="1">aero/scale/Cnda</property>
    <property value="1">aero/scale/Cndr</property>
    <property value="0">aero/bias/Cl0</property>
    <property value="0">aero/bias/Cm0</property>
    <property value="0">aero/bias/Cn0</property>
    <property value="0">aero/gear-pos-norm</property>

    <function name="aero/stall-sigma">
      <description>Beard-McLain stall blending sigma(alpha), 0 attached, 1 separated</description>
      <quotient><sum><value>1</value><exp><product><value>-50</value><difference><property>aero/alpha-rad</property><value>0.2792526803</value></difference></product></exp><exp><product><value>50</value><sum><property>aero/alpha-rad</property><value>0.2792526803</value></sum></product></exp></sum><product><sum><value>1</value><exp><product><value>-50</value><difference><property>aero/alpha-rad</property><value>0.2792526803</value></difference></product></exp></sum><sum><value>1</value><exp><product><value>50</value><sum><property>aero/alpha-rad</property><value>0.2792526803</value></sum></product></exp></sum></product></quotient>
    </function>
    <function name="aero/cl-attached">
      <description>attached-flow lift coefficient (all linear lift terms)</description>
      <sum>
        <product><value>0.25</value><property>aero/scale/CL0</property></product>
        <product><value>4.44</value><property>aero/scale/CLalpha</property><property>aero/alpha-rad</property></product>
        <product><value>3.8</value><property>aero/scale/CLq</property><property>velocities/q-aero-rad_sec</property><property>aero/ci2vel</property></product>
        <product><value>1.7</value><property>aero/scale/CLadot</property><property>aero/alphadot-rad_sec</property><property>aero/ci2vel</property></product>
        <product><value>0.355</value><property>aero/scale/CLde</property><property>fcs/elevator-pos-rad</property></product>
      </sum>
    </function>
    <function name="aero/cl-total">
      <description>lift coefficient with stall: (1 - sigma) CL_att + sigma 2 |sin a| sin a cos a</description>
      <sum>
        <product><difference><value>1</value><property>aero/stall-sigma</property></difference><property>aero/cl-attached</property></product>
        <product><property>aero/stall-sigma</property><value>2</value><abs><sin><property>aero/alpha-rad</property></sin></abs><sin><property>aero/alpha-rad</property></sin><cos><property>aero/alpha-rad</property></cos></product>
      </sum>
    </function>

    <axis name="LIFT">
      <function name="aero/force/lift">
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>aero/cl-total</property></product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/coefficient/CD0">
        <description>zero-lift drag</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><value>0.025</value><property>aero/scale/CD0</property></product>
      </function>
      <function name="aero/coefficient/CDi">
        <description>induced drag factor k = 1 / (pi e AR), e = 0.8</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>aero/cl-total</property><property>aero/cl-total</property><value>0.06562737443</value><property>aero/scale/CDi</property></product>
      </function>
      <function name="aero/coefficient/CDmach">
        <description>drag rise, times Mach^2</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>velocities/mach</property><property>velocities/mach</property><value>0.02</value><property>aero/scale/CDmach</property></product>
      </function>
      <function name="aero/coefficient/CDbeta">
        <description>drag due to sideslip, times beta^2</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>aero/beta-rad</property><property>aero/beta-rad</property><value>0.2</value><property>aero/scale/CDbeta</property></product>
      </function>
      <function name="aero/coefficient/CDde">
        <description>drag due to elevator, times de^2</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>fcs/elevator-pos-rad</property><property>fcs/elevator-pos-rad</property><value>0.3</value><property>aero/scale/CDde</property></product>
      </function>
      <function name="aero/coefficient/CDgear">
        <description>landing gear drag, times gear position</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>aero/gear-pos-norm</property><value>0.012</value><property>aero/scale/CDgear</property></product>
      </function>
      <function name="aero/coefficient/CDstall">
        <description>separated-flow drag 2 sin^2(alpha), blended by sigma</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>aero/stall-sigma</property><value>2</value><sin><property>aero/alpha-rad</property></sin><sin><property>aero/alpha-rad</property></sin></product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/coefficient/CYb">
        <description>side force due to sideslip</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>aero/beta-rad</property><value>-0.564</value><property>aero/scale/CYb</property></product>
      </function>
      <function name="aero/coefficient/CYp">
        <description>side force due to roll rate (Roskam C182)</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>velocities/p-aero-rad_sec</property><property>aero/bi2vel</property><value>-0.075</value><property>aero/scale/CYp</property></product>
      </function>
      <function name="aero/coefficient/CYr">
        <description>side force due to yaw rate (Roskam C182)</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>velocities/r-aero-rad_sec</property><property>aero/bi2vel</property><value>0.214</value><property>aero/scale/CYr</property></product>
      </function>
      <function name="aero/coefficient/CYdr">
        <description>side force due to rudder</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>fcs/rudder-pos-rad</property><value>0.157</value><property>aero/scale/CYdr</property></product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/coefficient/Cl0">
        <description>roll moment bias, plus runtime bias</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><sum><product><value>0</value><property>aero/scale/Cl0</property></product><property>aero/bias/Cl0</property></sum></product>
      </function>
      <function name="aero/coefficient/Clb">
        <description>dihedral effect</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>aero/beta-rad</property><value>-0.074</value><property>aero/scale/Clb</property></product>
      </function>
      <function name="aero/coefficient/Clp">
        <description>roll damping</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>velocities/p-aero-rad_sec</property><property>aero/bi2vel</property><value>-0.41</value><property>aero/scale/Clp</property></product>
      </function>
      <function name="aero/coefficient/Clr">
        <description>roll due to yaw rate</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>velocities/r-aero-rad_sec</property><property>aero/bi2vel</property><value>0.107</value><property>aero/scale/Clr</property></product>
      </function>
      <function name="aero/coefficient/Clda">
        <description>aileron roll power (positive aileron rolls right)</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>fcs/aileron-pos-rad</property><value>0.134</value><property>aero/scale/Clda</property></product>
      </function>
      <function name="aero/coefficient/Cldr">
        <description>roll due to rudder (Roskam C182)</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>fcs/rudder-pos-rad</property><value>0.0147</value><property>aero/scale/Cldr</property></product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/coefficient/Cm0">
        <description>pitch moment at zero alpha about the nominal CG, plus runtime bias</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property><sum><product><value>0</value><property>aero/scale/Cm0</property></product><property>aero/bias/Cm0</property></sum></product>
      </function>
      <function name="aero/coefficient/Cmalpha">
        <description>pitch stiffness</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property><property>aero/alpha-rad</property><value>-0.683</value><property>aero/scale/Cmalpha</property></product>
      </function>
      <function name="aero/coefficient/Cmq">
        <description>pitch damping</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property><property>velocities/q-aero-rad_sec</property><property>aero/ci2vel</property><value>-9.96</value><property>aero/scale/Cmq</property></product>
      </function>
      <function name="aero/coefficient/Cmadot">
        <description>pitch due to alpha rate</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property><property>aero/alphadot-rad_sec</property><property>aero/ci2vel</property><value>-4.36</value><property>aero/scale/Cmadot</property></product>
      </function>
      <function name="aero/coefficient/Cmde">
        <description>elevator pitch power</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property><property>fcs/elevator-pos-rad</property><value>-0.923</value><property>aero/scale/Cmde</property></product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/coefficient/Cn0">
        <description>yaw moment bias, plus runtime bias</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><sum><product><value>0</value><property>aero/scale/Cn0</property></product><property>aero/bias/Cn0</property></sum></product>
      </function>
      <function name="aero/coefficient/Cna">
        <description>yaw due to alpha (propeller P-factor)</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>aero/alpha-rad</property><value>-0.02</value><property>aero/scale/Cna</property></product>
      </function>
      <function name="aero/coefficient/Cnb">
        <description>weathercock stability</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>aero/beta-rad</property><value>0.071</value><property>aero/scale/Cnb</property></product>
      </function>
      <function name="aero/coefficient/Cnp">
        <description>yaw due to roll rate</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>velocities/p-aero-rad_sec</property><property>aero/bi2vel</property><value>-0.0575</value><property>aero/scale/Cnp</property></product>
      </function>
      <function name="aero/coefficient/Cnr">
        <description>yaw damping</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>velocities/r-aero-rad_sec</property><property>aero/bi2vel</property><value>-0.125</value><property>aero/scale/Cnr</property></product>
      </function>
      <function name="aero/coefficient/Cnda">
        <description>adverse yaw due to aileron</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>fcs/aileron-pos-rad</property><value>-0.0035</value><property>aero/scale/Cnda</property></product>
      </function>
      <function name="aero/coefficient/Cndr">
        <description>rudder yaw power (positive rudder yaws left)</description>
        <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>fcs/rudder-pos-rad</property><value>-0.072</value><property>aero/scale/Cndr</property></product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>

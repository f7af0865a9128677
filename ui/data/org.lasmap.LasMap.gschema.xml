<?xml version="1.0" encoding="UTF-8"?>
<schemalist gettext-domain="lasmap">
  <enum id="org.lasmap.LasMap.PositionKind">
    <value nick="stage" value="0"/>
    <value nick="real" value="1"/>
  </enum>
  <schema id="org.lasmap.LasMap" path="/org/lasmap/LasMap/">
    <key name="grid-show" type="b">
      <default>true</default>
      <summary>Show the grid</summary>
      <description>Whether the drawing area shows grid lines.</description>
    </key>
    <key name="grid-spacing" type="i">
      <range min="1" max="10"/>
      <default>1</default>
      <summary>Grid spacing (m)</summary>
      <description>Distance between grid lines: 1, 2, 5 or 10 metres.</description>
    </key>
    <key name="show-live-scan" type="b">
      <default>true</default>
      <summary>Show the live scan</summary>
      <description>Whether the laser's current scan is drawn.</description>
    </key>
    <key name="position-kind" enum="org.lasmap.LasMap.PositionKind">
      <default>'stage'</default>
      <summary>Kind of robot driven</summary>
      <description>"stage": velocity commands to a simulated robot; "real": motor percentages to the MD22 of the real robot.</description>
    </key>
    <key name="robot-speed" type="d">
      <range min="0" max="100"/>
      <default>50</default>
      <summary>Robot speed (% of the maximum)</summary>
      <description>The speed the navigation pad drives at.</description>
    </key>
    <key name="zoom" type="d">
      <range min="1" max="2000"/>
      <default>100</default>
      <summary>Zoom (%)</summary>
      <description>Zoom of the drawing area; at 100 % one pixel is one centimetre.</description>
    </key>
    <key name="server" type="s">
      <default>'127.0.0.1:7780'</default>
      <summary>Robot server</summary>
      <description>HOST:PORT of the lasmapd to connect to when none is given on the command line.</description>
    </key>
    <key name="window-size" type="(ii)">
      <default>(1024, 720)</default>
      <summary>Window size</summary>
      <description>Width and height of the main window.</description>
    </key>
    <key name="window-maximized" type="b">
      <default>false</default>
      <summary>Window maximized</summary>
      <description>Whether the main window is maximized.</description>
    </key>
  </schema>
</schemalist>

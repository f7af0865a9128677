<?xml version="1.0" encoding="UTF-8"?>
<gresources>
  <gresource prefix="/org/lasmap/LasMap">
    <file>gtk/menus.ui</file>
    <file>gtk/help-overlay.ui</file>
    <file>lasmap-window.ui</file>
    <file>lasmap.css</file>
    <file alias="icons/scalable/apps/org.lasmap.LasMap.svg">data/org.lasmap.LasMap.svg</file>
  </gresource>
</gresources>

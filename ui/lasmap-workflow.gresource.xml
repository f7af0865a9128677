<?xml version="1.0" encoding="UTF-8"?>
<!-- The map-building workflow's templates (the shell has its own bundle).
     Aliased to the bundle's top: the classes load them by file name. -->
<gresources>
  <gresource prefix="/org/lasmap/LasMap">
    <file preprocess="xml-stripblanks" alias="lasmap-align-panel.ui">mapping/lasmap-align-panel.ui</file>
    <file preprocess="xml-stripblanks" alias="lasmap-estimate-dialog.ui">mapping/lasmap-estimate-dialog.ui</file>
    <file preprocess="xml-stripblanks" alias="lasmap-pca-dialog.ui">pca/lasmap-pca-dialog.ui</file>
  </gresource>
</gresources>

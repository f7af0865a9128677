<?xml version="1.0" encoding="UTF-8"?>
<!-- The map-building workflow's templates (the shell has its own bundle). -->
<gresources>
  <gresource prefix="/org/lasmap/LasMap">
    <file preprocess="xml-stripblanks">lasmap-align-panel.ui</file>
    <file preprocess="xml-stripblanks">lasmap-estimate-dialog.ui</file>
    <file preprocess="xml-stripblanks">lasmap-pca-dialog.ui</file>
  </gresource>
</gresources>

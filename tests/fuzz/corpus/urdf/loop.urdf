<robot name="loop">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="ab" type="continuous"><parent link="a"/><child link="b"/></joint>
  <joint name="bc" type="continuous"><parent link="b"/><child link="c"/></joint>
  <joint name="cb" type="continuous"><parent link="c"/><child link="b"/></joint>
</robot>
